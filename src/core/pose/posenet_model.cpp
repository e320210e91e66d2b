#include "diffusion_facilitator/core/pose/posenet_model.h"

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>
#include <utility>

#include <nlohmann/json.hpp>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/sha256.h"

namespace diffusion_facilitator {
namespace {

constexpr char kTopologySha256[] = "a0070d53d9e2b085a9df22be217658f9416df055770a020ee0bef9bfa44ff0d4";
constexpr char kWeightsSha256[] = "15e9a22e499fe09307b077ee9bd37939987a5e20acb1a17506ccdf1cb72cd433";
constexpr char kInstallHint[] = "run scripts/install-models.sh to (re)install it";

std::string readWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError("PoseNet model file '" + path + "' is missing or unreadable; " + kInstallHint);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void verifyChecksum(const std::string& path, const std::string& expected) {
  if (expected.empty()) return;
  std::ifstream probe(path, std::ios::binary);
  if (!probe)
    throw FormatError("PoseNet model file '" + path + "' is missing (expected sha256 " + expected + "); " +
                      kInstallHint);
  const std::string got = sha256FileHex(path);
  if (got != expected)
    throw FormatError("PoseNet model file '" + path + "' is corrupt or another version: sha256 " + got + ", expected " +
                      expected + "; " + kInstallHint);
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

std::vector<std::string> stringListAttr(const nlohmann::json& attr, const char* key) {
  std::vector<std::string> out;
  if (!attr.contains(key)) return out;
  for (const auto& v : attr[key]["list"]["s"]) out.push_back(decodeBase64(v.get<std::string>()));
  return out;
}

struct WeightTensor {
  std::vector<int> shape;
  const float* data = nullptr;
  std::size_t count = 0;
};
using WeightMap = std::map<std::string, WeightTensor>;

// Step 1: the topology file as JSON, checked to be a TFJS graph model.
nlohmann::json parseTopology(const std::string& path) {
  nlohmann::json model;
  try {
    model = nlohmann::json::parse(readWholeFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw FormatError("PoseNet topology '" + path + "' is not valid JSON: " + e.what());
  }
  if (!model.contains("modelTopology") || !model.contains("weightsManifest"))
    throw FormatError("PoseNet topology '" + path + "': no modelTopology/weightsManifest (not a TFJS graph model)");
  return model;
}

// Step 2: the weights by name, pointing into `bytes` (little-endian float32, concatenated in manifest order),
// which must hold exactly what the manifest describes.
WeightMap mapWeights(const nlohmann::json& model, const std::string& bytes, const PoseNetModelFiles& files) {
  WeightMap weights;
  std::size_t offset_floats = 0;
  const std::size_t total_floats = bytes.size() / sizeof(float);
  for (const auto& group : model["weightsManifest"]) {
    for (const auto& entry : group["weights"]) {
      const std::string dtype = entry.value("dtype", "float32");
      if (dtype != "float32" || entry.contains("quantization"))
        throw FormatError("PoseNet topology '" + files.topology_path + "': weight '" + entry.value("name", "?") +
                          "' is " + dtype + "/quantized; only float32 is supported");
      WeightTensor tensor;
      tensor.count = 1;
      for (const auto& d : entry["shape"]) {
        tensor.shape.push_back(d.get<int>());
        tensor.count *= d.get<std::size_t>();
      }
      if (offset_floats + tensor.count > total_floats)
        throw FormatError("PoseNet weights '" + files.weights_path + "' are truncated: the manifest needs more than " +
                          std::to_string(bytes.size()) + " bytes");
      tensor.data = reinterpret_cast<const float*>(bytes.data()) + offset_floats;
      offset_floats += tensor.count;
      weights[entry["name"].get<std::string>()] = tensor;
    }
  }
  if (offset_floats * sizeof(float) != bytes.size())
    throw FormatError("PoseNet weights '" + files.weights_path + "' have " + std::to_string(bytes.size()) +
                      " bytes, the manifest describes " + std::to_string(offset_floats * sizeof(float)));
  return weights;
}

// A TF weight [kh, kw, in, out] (or [kh, kw, in, multiplier] for a depthwise convolution) repacked to
// OpenCV's [out, in / group, kh, kw].
cv::Mat repackKernel(const WeightTensor& w, bool depthwise) {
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
          const float v = w.data[((y * kw + x) * in_c + i) * s[3] + o];
          const int out_index = depthwise ? i * s[3] + o : o;
          const int in_index = depthwise ? 0 : i;
          k[((out_index * in_per_group + in_index) * kh + y) * kw + x] = v;
        }
  return kernel;
}

// Step 3: the graph, one cv::dnn convolution layer (plus its fused activations) per TF node, connected by
// name; step 4: the output heads, the nodes nobody reads.
class GraphBuilder {
 public:
  GraphBuilder(cv::dnn::Net& net, const WeightMap& weights, std::string topology_path)
      : net_(net), weights_(weights), topology_path_(std::move(topology_path)) {}

  void add(const nlohmann::json& node) {
    const std::string op = node["op"].get<std::string>();
    const std::string name = node["name"].get<std::string>();
    if (op == "Const") return;
    if (op == "Placeholder") {
      if (!input_name_.empty()) throw fail("more than one input placeholder");
      input_name_ = name;
      produced_[name] = {0, 1, name};
      return;
    }
    const bool depthwise = op == "FusedDepthwiseConv2dNative" || op == "DepthwiseConv2dNative";
    const bool conv = op == "_FusedConv2D" || op == "Conv2D";
    if (!depthwise && !conv) throw fail("node '" + name + "' has op " + op + ", which this builder does not support");
    addConvolution(node, name, depthwise);
  }

  const std::string& inputName() const {
    if (input_name_.empty()) throw fail("no input placeholder");
    return input_name_;
  }
  int layerCount() const { return layer_count_; }

  // The last layer of each head (a node nobody reads whose name contains the head's), and the stride of
  // the heads from the input.
  std::pair<std::vector<cv::String>, int> outputHeads(const std::vector<std::string>& heads) const {
    std::vector<cv::String> names(heads.size(), "");
    int stride = 1;
    for (const auto& [name, p] : produced_) {
      if (consumed_.count(name) || name == input_name_) continue;
      for (std::size_t h = 0; h < heads.size(); ++h)
        if (name.find(heads[h]) != std::string::npos) {
          names[h] = p.layer_name;
          stride = p.stride;
        }
    }
    for (std::size_t h = 0; h < heads.size(); ++h)
      if (names[h].empty()) throw fail("no output head named like '" + heads[h] + "'");
    return {names, stride};
  }

 private:
  struct Produced {
    int layer_id;
    int stride;  // accumulated stride from the input
    std::string layer_name;
  };

  FormatError fail(const std::string& what) const {
    return FormatError("PoseNet topology '" + topology_path_ + "': " + what);
  }

  void addConvolution(const nlohmann::json& node, const std::string& name, bool depthwise) {
    const nlohmann::json attr = node.value("attr", nlohmann::json::object());
    std::vector<std::string> inputs;
    for (const auto& in : node["input"]) inputs.push_back(in.get<std::string>());
    const std::vector<std::string> fused = stringListAttr(attr, "fused_ops");
    const bool has_bias = !fused.empty() && fused[0] == "BiasAdd";
    if (inputs.size() != (has_bias ? 3u : 2u)) throw fail("node '" + name + "' has an unexpected number of inputs");
    const auto src = produced_.find(inputs[0]);
    if (src == produced_.end()) throw fail("node '" + name + "' reads '" + inputs[0] + "', not produced before it");
    const auto w = weights_.find(inputs[1]);
    if (w == weights_.end() || w->second.shape.size() != 4) throw fail("node '" + name + "' lacks a 4-D weight");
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

    const std::vector<int>& s = w->second.shape;
    const int kh = s[0], kw = s[1], in_c = s[2];
    const int out_c = depthwise ? s[2] * s[3] : s[3];
    if (kh % 2 == 0 || kw % 2 == 0) throw fail("node '" + name + "' has an even kernel");

    cv::dnn::LayerParams lp;
    lp.name = name;
    lp.type = "Convolution";
    lp.set("kernel_h", kh);
    lp.set("kernel_w", kw);
    lp.set("stride_h", stride);
    lp.set("stride_w", stride);
    const bool same = padding.empty() || padding == "SAME";
    lp.set("pad_h", same ? (kh - 1) / 2 : 0);
    lp.set("pad_w", same ? (kw - 1) / 2 : 0);
    lp.set("num_output", out_c);
    lp.set("group", depthwise ? in_c : 1);
    lp.set("bias_term", has_bias);
    lp.blobs.push_back(repackKernel(w->second, depthwise));
    if (has_bias) {
      const auto b = weights_.find(inputs[2]);
      if (b == weights_.end() || static_cast<int>(b->second.count) != out_c)
        throw fail("node '" + name + "' has a bias of the wrong size");
      cv::Mat bias(1, out_c, CV_32F);
      std::memcpy(bias.ptr<float>(), b->second.data, out_c * sizeof(float));
      lp.blobs.push_back(bias);
    }
    int id = net_.addLayer(name, "Convolution", lp);
    std::string last_layer = name;
    net_.connect(src->second.layer_id, 0, id, 0);
    ++layer_count_;
    for (std::size_t f = has_bias ? 1 : 0; f < fused.size(); ++f) {
      id = addActivation(name, fused[f], id);
      last_layer = name + "/" + fused[f];
    }
    produced_[name] = {id, src->second.stride * stride, last_layer};
    consumed_.insert(inputs[0]);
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

  cv::dnn::Net& net_;
  const WeightMap& weights_;
  std::string topology_path_;
  std::map<std::string, Produced> produced_;
  std::set<std::string> consumed_;
  std::string input_name_;
  int layer_count_ = 0;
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

PoseNetModelFiles defaultPoseNetFiles(const std::string& model_dir) {
  const std::string dir = model_dir.empty() ? defaultModelDir() : model_dir;
  return {dir + "/posenet.json", dir + "/posenet.bin", kTopologySha256, kWeightsSha256};
}

PoseNetModel::PoseNetModel(const PoseNetModelFiles& files) {
  verifyChecksum(files.topology_path, files.topology_sha256);
  verifyChecksum(files.weights_path, files.weights_sha256);
  const nlohmann::json model = parseTopology(files.topology_path);
  const std::string weights_bytes = readWholeFile(files.weights_path);  // the weights point into it until built
  const WeightMap weights = mapWeights(model, weights_bytes, files);
  GraphBuilder graph(net_, weights, files.topology_path);
  for (const auto& node : model["modelTopology"]["node"]) graph.add(node);
  net_.setInputsNames({graph.inputName()});
  layer_count_ = graph.layerCount();
  std::tie(output_names_, output_stride_) =
      graph.outputHeads({"heatmap", "offset", "displacement_fwd", "displacement_bwd"});
}

PoseNetModel::Outputs PoseNetModel::forward(const cv::Mat& blob) {
  if (blob.dims != 4 || blob.size[1] != 3 || blob.type() != CV_32F)
    throw InputError("PoseNet expects an N x 3 x H x W float blob");
  if (!validInputSide(blob.size[2]) || !validInputSide(blob.size[3]))
    throw InputError("PoseNet input sides must be k*" + std::to_string(output_stride_) + "+1 pixels, got " +
                     std::to_string(blob.size[3]) + "x" + std::to_string(blob.size[2]));
  net_.setInput(blob);
  std::vector<cv::Mat> outs;
  net_.forward(outs, output_names_);
  return {outs[0], outs[1], outs[2], outs[3]};
}

}  // namespace diffusion_facilitator
