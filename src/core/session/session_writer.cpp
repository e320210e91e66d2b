#include "diffusion_facilitator/core/session/session_writer.h"

#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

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
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw FormatError(path + ": cannot open for writing");
    f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (!f.flush()) throw FormatError(path + ": write failed (disk full?)");
  }
  fs::rename(tmp, path);
}

SessionWriter::SessionWriter(const std::string& folder, const SessionWriterOptions& options)
    : folder_(folder), options_(options) {
  const fs::path root(folder);
  if (fs::exists(root / "session.yaml")) {
    if (!options.overwrite)
      throw InputError(folder + ": already holds a session (session.yaml); choose another folder or overwrite it");
    for (const char* sub : {"keypoints", "ground_truth", "frames"}) fs::remove_all(root / sub);
    fs::remove(root / "session.yaml");
  }
  std::error_code ec;
  fs::create_directories(root / "keypoints", ec);
  if (!ec && options.ground_truth) fs::create_directories(root / "ground_truth", ec);
  if (!ec && options.images) fs::create_directories(root / "frames", ec);
  if (ec) throw FormatError(folder + ": cannot create the session folder: " + ec.message());
}

void SessionWriter::writeKeypoints(const PeopleFrame& keypoints, const PeopleFrame* truth) {
  if (finished_) throw InputError(folder_ + ": session already finished");
  if (keypoints.frame_index != frames_)
    throw InputError(folder_ + ": frame " + std::to_string(keypoints.frame_index) + " given, expected frame " +
                     std::to_string(frames_));
  if (options_.ground_truth && truth == nullptr)
    throw InputError(folder_ + ": this session records ground truth; frame " + std::to_string(frames_) + " has none");
  const fs::path root(folder_);
  const std::string name = openPoseJsonFileName("frame", frames_);
  writeOpenPoseJsonFile((root / "keypoints" / name).string(), keypoints);
  if (options_.ground_truth) writeOpenPoseJsonFile((root / "ground_truth" / name).string(), *truth);
}

void SessionWriter::writeFrame(const PeopleFrame& keypoints, const PeopleFrame* truth, const cv::Mat* image) {
  if (options_.images && (image == nullptr || image->empty()))
    throw InputError(folder_ + ": this session records images; frame " + std::to_string(frames_) + " has none");
  writeKeypoints(keypoints, truth);
  if (options_.images)
    writeFileAtomic((fs::path(folder_) / "frames" / sessionFrameFileName(frames_)).string(),
                    encodeJpeg(*image, options_.jpeg_quality));
  ++frames_;
}

void SessionWriter::writeFrameEncoded(const PeopleFrame& keypoints, const PeopleFrame* truth,
                                      const std::vector<unsigned char>& jpeg) {
  if (options_.images && jpeg.empty())
    throw InputError(folder_ + ": this session records images; frame " + std::to_string(frames_) + " has none");
  writeKeypoints(keypoints, truth);
  if (options_.images)
    writeFileAtomic((fs::path(folder_) / "frames" / sessionFrameFileName(frames_)).string(), jpeg);
  ++frames_;
}

std::string SessionWriter::finish(SessionInfo info) {
  info.frame_count = frames_;
  info.frames_kind = options_.images ? "images" : (info.frames_kind == "video" ? "video" : "none");
  writeSessionInfo((fs::path(folder_) / "session.yaml").string(), info);
  finished_ = true;
  return folder_;
}

}  // namespace diffusion_facilitator
