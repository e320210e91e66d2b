#include "diffusion_facilitator/core/session/session_writer.h"

#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "diffusion_facilitator/core/config/output_path.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/session/openpose_json.h"

namespace diffusion_facilitator {
namespace fs = std::filesystem;

std::vector<unsigned char> encodeJpeg(const cv::Mat& bgr, int quality) {
  if (bgr.empty() || bgr.depth() != CV_8U || (bgr.channels() != 3 && bgr.channels() != 1))
    throw InputError("encodeJpeg: expected a non-empty 8-bit BGR image");
  std::vector<unsigned char> out;
  if (!cv::imencode(".jpg", bgr, out, {cv::IMWRITE_JPEG_QUALITY, quality}))
    throw InputError("encodeJpeg: OpenCV could not encode the image");
  return out;
}

void writeFileAtomic(const std::string& path, const std::vector<unsigned char>& bytes) {
  writeFileAtomically(path, std::string(bytes.begin(), bytes.end()));
}

namespace {

constexpr const char* kStaging = ".session.tmp";
constexpr const char* kReplaced = ".session.old";
// The parts of a session folder that a new session replaces (session.yaml handled last).
const char* const kParts[] = {"keypoints", "ground_truth", "frames"};

}  // namespace

SessionWriter::SessionWriter(const std::string& folder, const SessionWriterOptions& options)
    : folder_(folder), staging_(folder), options_(options) {
  const fs::path root(folder);
  std::error_code ec;
  if (fs::exists(root / "session.yaml")) {
    if (!options.overwrite)
      throw InputError(folder + ": already holds a session (session.yaml); choose another folder or overwrite it");
    // Leftovers of a replacement that was killed are ours to remove; the session in the folder stays whole.
    fs::remove_all(root / kStaging, ec);
    fs::remove_all(root / kReplaced, ec);
    staging_ = (root / kStaging).string();
  }
  const fs::path stage(staging_);
  ec.clear();
  fs::create_directories(stage / "keypoints", ec);
  if (!ec && options.ground_truth) fs::create_directories(stage / "ground_truth", ec);
  if (!ec && options.images) fs::create_directories(stage / "frames", ec);
  if (ec)
    throw FormatError(folder + ": cannot create the session folder: " + ec.message() + writeFailureHint(ec.value()));
}

SessionWriter::~SessionWriter() {
  if (finished_ || staging_ == folder_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

std::string SessionWriter::partPath(const std::string& name) const { return (fs::path(staging_) / name).string(); }

void SessionWriter::writeKeypoints(const PeopleFrame& keypoints, const PeopleFrame* truth) {
  if (finished_) throw InputError(folder_ + ": session already finished");
  if (keypoints.frame_index != frames_)
    throw InputError(folder_ + ": frame " + std::to_string(keypoints.frame_index) + " given, expected frame " +
                     std::to_string(frames_));
  if (options_.ground_truth && truth == nullptr)
    throw InputError(folder_ + ": this session records ground truth; frame " + std::to_string(frames_) + " has none");
  const fs::path root(staging_);
  const std::string name = openPoseJsonFileName("frame", frames_);
  writeOpenPoseJsonFile((root / "keypoints" / name).string(), keypoints);
  if (options_.ground_truth) writeOpenPoseJsonFile((root / "ground_truth" / name).string(), *truth);
}

void SessionWriter::writeFrame(const PeopleFrame& keypoints, const PeopleFrame* truth, const cv::Mat* image) {
  if (options_.images && (image == nullptr || image->empty()))
    throw InputError(folder_ + ": this session records images; frame " + std::to_string(frames_) + " has none");
  writeKeypoints(keypoints, truth);
  if (options_.images)
    writeFileAtomic((fs::path(staging_) / "frames" / sessionFrameFileName(frames_)).string(),
                    encodeJpeg(*image, options_.jpeg_quality));
  ++frames_;
}

void SessionWriter::writeFrameEncoded(const PeopleFrame& keypoints, const PeopleFrame* truth,
                                      const std::vector<unsigned char>& jpeg) {
  if (options_.images && jpeg.empty())
    throw InputError(folder_ + ": this session records images; frame " + std::to_string(frames_) + " has none");
  writeKeypoints(keypoints, truth);
  if (options_.images) writeFileAtomic((fs::path(staging_) / "frames" / sessionFrameFileName(frames_)).string(), jpeg);
  ++frames_;
}

std::string SessionWriter::finish(SessionInfo info) {
  info.frame_count = frames_;
  info.frames_kind = options_.images ? "images" : (info.frames_kind == "video" ? "video" : "none");
  if (staging_ == folder_) {
    writeSessionInfo((fs::path(folder_) / "session.yaml").string(), info);
    finished_ = true;
    return folder_;
  }
  // Replacing: the new session is complete in the staging folder. The old parts move aside (session.yaml
  // first, so that the folder is never a complete-looking mixture), the new ones move in (session.yaml
  // last), then the old ones are removed. Renames within one folder: no copy, no space needed.
  writeSessionInfo((fs::path(staging_) / "session.yaml").string(), info);
  const fs::path root(folder_), stage(staging_), old = root / kReplaced;
  try {
    fs::create_directories(old);
    fs::rename(root / "session.yaml", old / "session.yaml");
    for (const char* part : kParts)
      if (fs::exists(root / part)) fs::rename(root / part, old / part);
    for (const auto& entry : fs::directory_iterator(stage)) {
      const std::string name = entry.path().filename().string();
      if (name == "session.yaml") continue;
      if (fs::exists(root / name) && !fs::exists(old / name)) fs::rename(root / name, old / name);
      fs::rename(entry.path(), root / name);
    }
    fs::rename(stage / "session.yaml", root / "session.yaml");
  } catch (const fs::filesystem_error& e) {
    throw FormatError(folder_ + ": cannot move the new session into place: " + e.what() + "; the old one is in " +
                      old.string() + ", the new one in " + stage.string());
  }
  std::error_code ec;
  fs::remove_all(old, ec);
  fs::remove_all(stage, ec);
  finished_ = true;
  return folder_;
}

}  // namespace diffusion_facilitator
