// Draws recorded keypoints (a session folder or a folder of OpenPose JSON) as the "plotted" observations the
// policy sees, one PNG per frame: a quick look at what a plotted-conditioned model is given.
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "diffusion_facilitator/core/config/command_line.h"
#include "diffusion_facilitator/core/config/output_path.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/frame_size.h"
#include "diffusion_facilitator/core/pose/pose_plot.h"
#include "diffusion_facilitator/core/session/openpose_json.h"
#include "diffusion_facilitator/core/session/session.h"

namespace df = diffusion_facilitator;
namespace fs = std::filesystem;

namespace {

// The output rule for a folder of images: not the input (or inside it), not a file, and no plotted_*.png of
// an earlier run replaced without --overwrite. Checked before any work.
void checkOutputFolder(const fs::path& out, const std::string& input, bool overwrite) {
  df::checkOutputFolder(out.string(), {input}, "--out");
  std::error_code ec;
  if (overwrite || !fs::is_directory(out, ec)) return;
  for (const auto& entry : fs::directory_iterator(out, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("plotted_", 0) == 0 && entry.path().extension() == ".png")
      throw df::InputError("--out " + out.string() + ": already holds plotted images (" + name +
                           "); nothing was overwritten (choose another folder or pass --overwrite)");
  }
}

int plotKeypoints(int argc, char** argv) {
  df::CommandLine cli(
      "plot_keypoints", "Draws keypoints as plotted observations (PNG per frame).",
      {{"input", "session folder or folder of OpenPose *_keypoints.json files", ""},
       {"out", "output folder for the PNG files", ""},
       {"size", "output image size in pixels", "128"},
       {"width", "source frame width (OpenPose folders carry no size)", std::to_string(df::kDefaultFrameWidth)},
       {"height", "source frame height", std::to_string(df::kDefaultFrameHeight)},
       {"max-frames", "stop after this many frames (0 = all)", "0"},
       {"overwrite", "replace plotted_*.png files already in --out", "", true}});
  cli.withoutConfig();
  if (!cli.parse(argc, argv)) return 0;
  const std::string input = cli.require("input");
  const fs::path out = cli.require("out");
  df::PosePlotOptions options;
  options.size = static_cast<int>(cli.getInt("size"));
  const long max_frames = cli.getInt("max-frames");
  checkOutputFolder(out, input, cli.flag("overwrite"));

  std::vector<df::PeopleFrame> frames;
  if (fs::exists(fs::path(input) / "session.yaml")) {
    const df::Session session = df::Session::open(input);
    for (std::int64_t i = 0; i < session.frameCount() && (max_frames == 0 || i < max_frames); ++i)
      frames.push_back(session.keypoints(i));
  } else {
    frames = df::readOpenPoseJsonFolder(input);
    for (auto& f : frames) {
      f.image_width = f.image_width > 0 ? f.image_width : static_cast<int>(cli.getInt("width"));
      f.image_height = f.image_height > 0 ? f.image_height : static_cast<int>(cli.getInt("height"));
    }
    if (max_frames > 0 && static_cast<long>(frames.size()) > max_frames)
      frames.resize(static_cast<std::size_t>(max_frames));
  }
  fs::create_directories(out);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const fs::path path = out / ("plotted_" + std::to_string(1000000 + i).substr(1) + ".png");
    std::vector<unsigned char> png;
    if (!cv::imencode(".png", df::plotPeople(frames[i], options), png))
      throw df::FormatError(path.string() + ": OpenCV could not encode the PNG");
    df::writeFileAtomically(path.string(), std::string(png.begin(), png.end()));
  }
  std::cout << "plot_keypoints: wrote " << frames.size() << " plotted images (" << options.size << "x" << options.size
            << ") to " << out.string() << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return df::runTool("plot_keypoints", plotKeypoints, argc, argv); }
