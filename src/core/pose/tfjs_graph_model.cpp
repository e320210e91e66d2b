#include "diffusion_facilitator/core/pose/tfjs_graph_model.h"

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include <nlohmann/json.hpp>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/sha256.h"

namespace diffusion_facilitator {
namespace {

constexpr char kInstallHint[] = "run scripts/install-models.sh to (re)install it";

std::string readWholeFile(const std::string& path, const std::string& model) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(model + " model file '" + path + "' is missing or unreadable; " + kInstallHint);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void verifyChecksum(const std::string& path, const std::string& expected, const std::string& model) {
  if (expected.empty()) return;
  std::ifstream probe(path, std::ios::binary);
  if (!probe)
    throw FormatError(model + " model file '" + path + "' is missing (expected sha256 " + expected + "); " +
                      kInstallHint);
  const std::string got = sha256FileHex(path);
  if (got != expected)
    throw FormatError(model + " model file '" + path + "' is corrupt or another version: sha256 " + got +
                      ", expected " + expected + "; " + kInstallHint);
}

// A TF attribute list of ints ("strides", "dilations"), empty if absent.
std::vector<int> intList(const nlohmann::json& attr, const char* key) {
  std::vector<int> out;
  if (!attr.contains(key)) return out;
  for (const auto& v : attr[key]["list"]["i"]) out.push_back(std::stoi(v.get<std::string>()));
  return out;
}

// TFJS stores string attributes base64-encoded.
std::string decodeBase64(const std::string& in) {
  static const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  // Only the bits not yet emitted are kept (at most 14), so the buffer never overflows.
  unsigned buffer = 0;
  int bits = 0;
  for (char c : in) {
    if (c == '=') break;
    const auto pos = alphabet.find(c);
    if (pos == std::string::npos) continue;
    buffer = ((buffer << 6) | static_cast<unsigned>(pos)) & 0x3fffu;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((buffer >> bits) & 0xff));
    }
  }
  return out;
}

std::string stringAttr(const nlohmann::json& attr, const char* key) {
  if (!attr.contains(key) || !attr[key].contains("s")) return "";
  return decodeBase64(attr[key]["s"].get<std::string>());
}

bool boolAttr(const nlohmann::json& attr, const char* key) { return attr.contains(key) && attr[key].value("b", false); }

std::vector<std::string> stringListAttr(const nlohmann::json& attr, const char* key) {
  std::vector<std::string> out;
  if (!attr.contains(key)) return out;
  for (const auto& v : attr[key]["list"]["s"]) out.push_back(decodeBase64(v.get<std::string>()));
  return out;
}

// A node's data inputs by node name: control inputs ("^name") dropped, an output index (":1") kept apart.
struct NodeInput {
  std::string node;
  int output = 0;
};
std::vector<NodeInput> dataInputs(const nlohmann::json& node) {
  std::vector<NodeInput> out;
  if (!node.contains("input")) return out;
  for (const auto& in : node["input"]) {
    const std::string s = in.get<std::string>();
    if (!s.empty() && s[0] == '^') continue;
    const auto colon = s.rfind(':');
    if (colon != std::string::npos && colon + 1 < s.size() &&
        s.find_first_not_of("0123456789", colon + 1) == std::string::npos)
      out.push_back({s.substr(0, colon), std::stoi(s.substr(colon + 1))});
    else
      out.push_back({s, 0});
  }
  return out;
}

// Built outside the loops that throw it (a message, not a hot path).
FormatError unsupportedWeight(const std::string& model, const std::string& topology, const std::string& weight,
                              const std::string& dtype, const std::string& quantized) {
  std::string what = model + " topology '" + topology + "': weight '" + weight + "' is " + dtype;
  if (!quantized.empty()) what += " quantized to " + quantized;
  what += "; only float32, float16-quantized float32 and int32 are supported";
  return FormatError(what);
}

// The weights by name, float32 (float16-quantized ones dequantized); int32 constants (shapes, indices)
// kept apart. The file must hold exactly what the manifest describes.
struct Weights {
  struct Tensor {
    std::vector<int> shape;
    std::vector<float> values;
  };
  std::map<std::string, Tensor> floats;
  std::map<std::string, std::vector<int>> ints;
};

Weights readWeights(const nlohmann::json& model, const std::string& bytes, const ModelFiles& files,
                    const std::string& name) {
  Weights weights;
  std::size_t offset = 0;
  for (const auto& group : model["weightsManifest"]) {
    for (const auto& entry : group["weights"]) {
      const std::string weight = entry.value("name", "?");
      const std::string dtype = entry.value("dtype", "float32");
      std::string quantized;
      if (entry.contains("quantization")) quantized = entry["quantization"].value("dtype", "?");
      std::size_t count = 1;
      std::vector<int> shape;
      for (const auto& d : entry["shape"]) {
        shape.push_back(d.get<int>());
        count *= d.get<std::size_t>();
      }
      std::size_t element = 0;
      if ((dtype == "float32" || dtype == "int32") && quantized.empty()) {
        element = 4;
      } else if (dtype == "float32" && quantized == "float16") {
        element = 2;
      } else {
        throw unsupportedWeight(name, files.topology_path, weight, dtype, quantized);
      }
      if (offset + count * element > bytes.size())
        throw FormatError(name + " weights '" + files.weights_path + "' are truncated: the manifest needs more than " +
                          std::to_string(bytes.size()) + " bytes");
      const char* data = bytes.data() + offset;
      offset += count * element;
      if (dtype == "int32") {
        std::vector<int> values(count);
        std::memcpy(values.data(), data, count * sizeof(int));
        weights.ints[weight] = std::move(values);
        continue;
      }
      Weights::Tensor tensor{shape, std::vector<float>(count)};
      if (element == 4) {
        std::memcpy(tensor.values.data(), data, count * sizeof(float));
      } else {
        std::vector<std::uint16_t> half(count);
        std::memcpy(half.data(), data, count * sizeof(std::uint16_t));
        cv::Mat(1, static_cast<int>(count), CV_16F, half.data())
            .convertTo(cv::Mat(1, static_cast<int>(count), CV_32F, tensor.values.data()), CV_32F);
      }
      weights.floats[weight] = std::move(tensor);
    }
  }
  if (offset != bytes.size())
    throw FormatError(name + " weights '" + files.weights_path + "' have " + std::to_string(bytes.size()) +
                      " bytes, the manifest describes " + std::to_string(offset));
  return weights;
}

// A TF weight [kh, kw, in, out] (or [kh, kw, in, multiplier] for a depthwise convolution) repacked to
// OpenCV's [out, in / group, kh, kw].
cv::Mat repackKernel(const Weights::Tensor& w, bool depthwise) {
  const std::vector<int>& s = w.shape;
  const int kh = s[0], kw = s[1], in_c = s[2];
  const int out_c = depthwise ? s[2] * s[3] : s[3];
  const int in_per_group = depthwise ? 1 : in_c;
  cv::Mat kernel({out_c, in_per_group, kh, kw}, CV_32F);
  float* k = kernel.ptr<float>();
  for (int y = 0; y < kh; ++y)
    for (int x = 0; x < kw; ++x)
      for (int i = 0; i < in_c; ++i)
        for (int o = 0; o < s[3]; ++o) {
          const float v = w.values[((y * kw + x) * in_c + i) * s[3] + o];
          const int out_index = depthwise ? i * s[3] + o : o;
          const int in_index = depthwise ? 0 : i;
          k[((out_index * in_per_group + in_index) * kh + y) * kw + x] = v;
        }
  return kernel;
}

bool isConvolution(const std::string& op) { return op == "_FusedConv2D" || op == "Conv2D"; }
bool isDepthwise(const std::string& op) { return op == "FusedDepthwiseConv2dNative" || op == "DepthwiseConv2dNative"; }
bool isLayerOp(const std::string& op) {
  return isConvolution(op) || isDepthwise(op) || op == "AddV2" || op == "Add" || op == "ResizeBilinear";
}

// The graph: one cv::dnn layer (plus its fused activations) per TF node the heads need, connected by name.
class GraphBuilder {
 public:
  GraphBuilder(cv::dnn::Net& net, const nlohmann::json& model, const Weights& weights, const ModelFiles& files,
               const TfjsGraphSpec& spec)
      : net_(net), weights_(weights), spec_(spec), topology_path_(files.topology_path) {
    for (const auto& node : model["modelTopology"]["node"]) {
      const std::string name = node["name"].get<std::string>();
      order_.push_back(name);
      nodes_[name] = node;
    }
  }

  // Builds every node between the input and the heads; returns the heads' last layers.
  std::vector<cv::String> build() {
    const std::vector<std::string> heads = resolveHeads();
    const std::set<std::string> needed = neededNodes(heads);
    for (const std::string& name : order_) {
      if (!needed.count(name)) continue;
      const nlohmann::json& node = nodes_.at(name);
      const std::string op = node["op"].get<std::string>();
      if (name == inputNode()) {
        produced_[name] = {0, 1, name};
      } else if (isConvolution(op) || isDepthwise(op)) {
        addConvolution(node, name, isDepthwise(op));
      } else if (op == "AddV2" || op == "Add") {
        addSum(node, name);
      } else if (op == "ResizeBilinear") {
        addResize(node, name);
      } else {
        throw unsupportedOp(name, op);
      }
    }
    std::vector<cv::String> outputs;
    for (const std::string& head : heads) {
      const Produced& p = producedBy(head, head);
      if (!outputs.empty() && p.stride != stride_) throw fail("the heads have different strides");
      stride_ = p.stride;
      outputs.push_back(p.layer_name);
    }
    return outputs;
  }

  int layerCount() const { return layer_count_; }
  int stride() const { return stride_; }
  std::string inputName() const { return inputNode(); }

 private:
  struct Produced {
    int layer_id;
    int stride;  // accumulated stride from the input
    std::string layer_name;
  };

  FormatError fail(const std::string& what) const {
    return FormatError(spec_.model_name + " topology '" + topology_path_ + "': " + what);
  }
  FormatError unsupportedOp(const std::string& node, const std::string& op) const {
    return fail("node '" + node + "' has op " + op + ", which this builder does not support");
  }

  std::string inputNode() const {
    if (!spec_.input_node.empty()) return spec_.input_node;
    std::string found;
    for (const std::string& name : order_)
      if (nodes_.at(name)["op"] == "Placeholder") {
        if (!found.empty()) throw fail("more than one input placeholder");
        found = name;
      }
    if (found.empty()) throw fail("no input placeholder");
    return found;
  }

  // Per head pattern: among the layers whose name contains it, the one no other of them reads.
  std::vector<std::string> resolveHeads() const {
    std::vector<std::string> heads;
    for (const std::string& pattern : spec_.heads) {
      std::set<std::string> candidates;
      for (const std::string& name : order_)
        if (name.find(pattern) != std::string::npos && isLayerOp(nodes_.at(name)["op"].get<std::string>()))
          candidates.insert(name);
      std::set<std::string> read;
      for (const std::string& c : candidates)
        for (const NodeInput& in : dataInputs(nodes_.at(c)))
          if (candidates.count(in.node)) read.insert(in.node);
      std::vector<std::string> last;
      for (const std::string& c : candidates)
        if (!read.count(c)) last.push_back(c);
      if (last.size() != 1)
        throw fail(last.empty() ? "no output head named like '" + pattern + "'"
                                : "more than one output head named like '" + pattern + "'");
      heads.push_back(last.front());
    }
    return heads;
  }

  // The non-constant nodes the heads depend on, back to the input node.
  std::set<std::string> neededNodes(const std::vector<std::string>& heads) const {
    const std::string input = inputNode();
    if (!nodes_.count(input)) throw fail("no input node '" + input + "'");
    std::set<std::string> needed;
    std::vector<std::string> todo(heads.begin(), heads.end());
    while (!todo.empty()) {
      const std::string name = todo.back();
      todo.pop_back();
      if (needed.count(name)) continue;
      const auto node = nodes_.find(name);
      if (node == nodes_.end()) throw fail("a node reads '" + name + "', which the graph does not have");
      if (node->second["op"] == "Const") continue;
      needed.insert(name);
      if (name == input) continue;
      // A resize's size is a shape computation, read as a zoom factor (sizeOf), not built.
      const std::vector<NodeInput> inputs = dataInputs(node->second);
      const std::size_t data_inputs = node->second["op"] == "ResizeBilinear" ? 1 : inputs.size();
      for (std::size_t i = 0; i < data_inputs && i < inputs.size(); ++i) todo.push_back(inputs[i].node);
    }
    if (!needed.count(input)) throw fail("the heads do not depend on the input node '" + input + "'");
    return needed;
  }

  const Produced& producedBy(const std::string& input, const std::string& reader) const {
    const auto src = produced_.find(input);
    if (src == produced_.end()) throw fail("node '" + reader + "' reads '" + input + "', not produced before it");
    return src->second;
  }

  void addConvolution(const nlohmann::json& node, const std::string& name, bool depthwise) {
    const nlohmann::json attr = node.value("attr", nlohmann::json::object());
    const std::vector<NodeInput> inputs = dataInputs(node);
    const std::vector<std::string> fused = stringListAttr(attr, "fused_ops");
    const bool has_bias = !fused.empty() && fused[0] == "BiasAdd";
    if (inputs.size() != (has_bias ? 3u : 2u)) throw fail("node '" + name + "' has an unexpected number of inputs");
    const Produced& src = producedBy(inputs[0].node, name);
    const auto w = weights_.floats.find(inputs[1].node);
    if (w == weights_.floats.end() || w->second.shape.size() != 4) throw fail("node '" + name + "' lacks a 4-D weight");
    const std::string data_format = stringAttr(attr, "data_format");
    if (!data_format.empty() && data_format != "NHWC")
      throw fail("node '" + name + "' is " + data_format + ", not NHWC");
    const std::vector<int> strides = intList(attr, "strides");
    const std::vector<int> dilations = intList(attr, "dilations");
    const int stride = strides.size() == 4 ? strides[1] : 1;
    if (strides.size() == 4 && strides[1] != strides[2]) throw fail("node '" + name + "' has unequal strides");
    for (int d : dilations)
      if (d != 1) throw fail("node '" + name + "' is dilated, which this builder does not support");
    const std::string padding = stringAttr(attr, "padding");
    if (!padding.empty() && padding != "SAME" && padding != "VALID")
      throw fail("node '" + name + "' has " + padding + " padding, which this builder does not support");

    const std::vector<int>& s = w->second.shape;
    const int kh = s[0], kw = s[1], in_c = s[2];
    const int out_c = depthwise ? s[2] * s[3] : s[3];

    cv::dnn::LayerParams lp;
    lp.name = name;
    lp.type = "Convolution";
    lp.set("kernel_h", kh);
    lp.set("kernel_w", kw);
    lp.set("stride_h", stride);
    lp.set("stride_w", stride);
    // cv::dnn's SAME is TensorFlow's, including the extra row and column at the end when the padding an
    // even input needs is odd (checked against hand-computed outputs).
    lp.set("pad_mode", padding == "VALID" ? "VALID" : "SAME");
    lp.set("num_output", out_c);
    lp.set("group", depthwise ? in_c : 1);
    lp.set("bias_term", has_bias);
    lp.blobs.push_back(repackKernel(w->second, depthwise));
    if (has_bias) {
      const auto b = weights_.floats.find(inputs[2].node);
      if (b == weights_.floats.end() || static_cast<int>(b->second.values.size()) != out_c)
        throw fail("node '" + name + "' has a bias of the wrong size");
      cv::Mat bias(1, out_c, CV_32F);
      std::memcpy(bias.ptr<float>(), b->second.values.data(), out_c * sizeof(float));
      lp.blobs.push_back(bias);
    }
    int id = net_.addLayer(name, "Convolution", lp);
    std::string last_layer = name;
    net_.connect(src.layer_id, 0, id, 0);
    ++layer_count_;
    for (std::size_t f = has_bias ? 1 : 0; f < fused.size(); ++f) {
      id = addActivation(name, fused[f], id);
      last_layer = name + "/" + fused[f];
    }
    produced_[name] = {id, src.stride * stride, last_layer};
  }

  // A fused activation after layer `after`; returns its layer id.
  int addActivation(const std::string& node_name, const std::string& op, int after) {
    cv::dnn::LayerParams act;
    act.name = node_name + "/" + op;
    if (op == "Relu6") {
      act.type = "ReLU6";
      act.set("min_value", 0.0f);
      act.set("max_value", 6.0f);
    } else if (op == "Relu") {
      act.type = "ReLU";
    } else {
      throw fail("node '" + node_name + "' fuses " + op + ", which this builder does not support");
    }
    const int act_id = net_.addLayer(act.name, act.type, act);
    net_.connect(after, 0, act_id, 0);
    ++layer_count_;
    return act_id;
  }

  // The sum of two produced tensors of one shape (a residual connection, an FPN merge).
  void addSum(const nlohmann::json& node, const std::string& name) {
    const std::vector<NodeInput> inputs = dataInputs(node);
    if (inputs.size() != 2) throw fail("node '" + name + "' does not add two tensors");
    const Produced& a = producedBy(inputs[0].node, name);
    const Produced& b = producedBy(inputs[1].node, name);
    if (a.stride != b.stride) throw fail("node '" + name + "' adds tensors of different strides");
    cv::dnn::LayerParams lp;
    lp.name = name;
    lp.type = "Eltwise";
    lp.set("operation", "sum");
    const int id = net_.addLayer(name, "Eltwise", lp);
    net_.connect(a.layer_id, 0, id, 0);
    net_.connect(b.layer_id, 0, id, 1);
    ++layer_count_;
    produced_[name] = {id, a.stride, name};
  }

  // The zoom factor of a resize whose size is its input's own size times a constant (Keras UpSampling2D:
  // Mul(StridedSlice(Shape(x)), Const)), the only form this builder reads.
  int zoomOf(const std::string& size_node, const std::string& resized, const std::string& reader) const {
    const auto unsupported = [&] {
      return fail("node '" + reader + "' resizes to a size this builder cannot read (only input size x constant)");
    };
    const auto mul = nodes_.find(size_node);
    if (mul == nodes_.end() || mul->second["op"] != "Mul") throw unsupported();
    const std::vector<NodeInput> factors = dataInputs(mul->second);
    if (factors.size() != 2) throw unsupported();
    const auto slice = nodes_.find(factors[0].node);
    const auto constant = weights_.ints.find(factors[1].node);
    if (slice == nodes_.end() || slice->second["op"] != "StridedSlice" || constant == weights_.ints.end() ||
        constant->second.size() != 2 || constant->second[0] != constant->second[1] || constant->second[0] < 1)
      throw unsupported();
    const std::vector<NodeInput> sliced = dataInputs(slice->second);
    const auto shape = sliced.empty() ? nodes_.end() : nodes_.find(sliced[0].node);
    if (shape == nodes_.end() || shape->second["op"] != "Shape" || dataInputs(shape->second).empty() ||
        dataInputs(shape->second)[0].node != resized)
      throw unsupported();
    return constant->second[0];
  }

  void addResize(const nlohmann::json& node, const std::string& name) {
    const nlohmann::json attr = node.value("attr", nlohmann::json::object());
    const std::vector<NodeInput> inputs = dataInputs(node);
    if (inputs.size() != 2) throw fail("node '" + name + "' has an unexpected number of inputs");
    const Produced& src = producedBy(inputs[0].node, name);
    const int zoom = zoomOf(inputs[1].node, inputs[0].node, name);
    if (src.stride % zoom != 0) throw fail("node '" + name + "' zooms past the input's resolution");
    cv::dnn::LayerParams lp;
    lp.name = name;
    lp.type = "Resize";
    lp.set("interpolation", "bilinear");
    lp.set("zoom_factor_x", zoom);
    lp.set("zoom_factor_y", zoom);
    lp.set("align_corners", boolAttr(attr, "align_corners"));
    lp.set("half_pixel_centers", boolAttr(attr, "half_pixel_centers"));
    const int id = net_.addLayer(name, "Resize", lp);
    net_.connect(src.layer_id, 0, id, 0);
    ++layer_count_;
    produced_[name] = {id, src.stride / zoom, name};
  }

  cv::dnn::Net& net_;
  const Weights& weights_;
  const TfjsGraphSpec& spec_;
  std::string topology_path_;
  std::vector<std::string> order_;
  std::map<std::string, nlohmann::json> nodes_;
  std::map<std::string, Produced> produced_;
  int layer_count_ = 0;
  int stride_ = 1;
};

}  // namespace

std::string defaultModelDir() {
  if (const char* dir = std::getenv("DF_MODEL_DIR"); dir && *dir) return dir;
  std::string cache;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) {
    cache = xdg;
  } else if (const char* home = std::getenv("HOME"); home && *home) {
    cache = std::string(home) + "/.cache";
  } else {
    cache = ".cache";
  }
  return cache + "/diffusion_facilitator/models";
}

TfjsGraphModel::TfjsGraphModel(const ModelFiles& files, const TfjsGraphSpec& spec) {
  const std::string& name = spec.model_name;
  verifyChecksum(files.topology_path, files.topology_sha256, name);
  verifyChecksum(files.weights_path, files.weights_sha256, name);
  nlohmann::json model;
  try {
    model = nlohmann::json::parse(readWholeFile(files.topology_path, name));
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(name + " topology '" + files.topology_path + "' is not valid JSON: " + e.what());
  }
  if (!model.contains("modelTopology") || !model.contains("weightsManifest") ||
      !model["modelTopology"].contains("node"))
    throw FormatError(name + " topology '" + files.topology_path +
                      "': no modelTopology/weightsManifest (not a TFJS graph model)");
  const Weights weights = readWeights(model, readWholeFile(files.weights_path, name), files, name);
  GraphBuilder graph(net_, model, weights, files, spec);
  output_layers_ = graph.build();
  net_.setInputsNames({graph.inputName()});
  layer_count_ = graph.layerCount();
  output_stride_ = graph.stride();
}

std::vector<cv::Mat> TfjsGraphModel::forward(const cv::Mat& blob) {
  net_.setInput(blob);
  std::vector<cv::Mat> outs;
  net_.forward(outs, output_layers_);
  return outs;
}

}  // namespace diffusion_facilitator
