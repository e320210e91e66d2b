// Writes a session folder (the form of session.h) frame by frame, so a long session never sits in memory.
// session.yaml is written last, by finish(): a folder without it is an unfinished session, never mistaken
// for a complete one. A session that replaces another (overwrite) is written beside it, in the folder's
// `.session.tmp/`, and swapped in by finish(): until then the old session is whole, and a failure (a full
// disk, an exception) removes the new parts and leaves it as it was.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "diffusion_facilitator/core/pose/keypoint.h"
#include "diffusion_facilitator/core/session/session.h"

namespace diffusion_facilitator {

struct SessionWriterOptions {
  bool ground_truth = true;  // write ground_truth/
  bool images = false;       // write frames/
  int jpeg_quality = 90;
  bool overwrite = false;  // replace an existing session in the folder (kept until finish())
};

class SessionWriter {
 public:
  // Creates the folder. Throws InputError if it already holds a session (session.yaml) and overwrite is
  // off, FormatError if it cannot be created.
  SessionWriter(const std::string& folder, const SessionWriterOptions& options);
  // An unfinished writer removes what it staged (a replaced session stays as it was).
  ~SessionWriter();
  SessionWriter(const SessionWriter&) = delete;
  SessionWriter& operator=(const SessionWriter&) = delete;

  // Frames must come in order 0, 1, 2, ...; throws InputError otherwise. `truth` is required when the
  // writer was opened with ground_truth, `image` (BGR 8-bit) when with images.
  void writeFrame(const PeopleFrame& keypoints, const PeopleFrame* truth = nullptr, const cv::Mat* image = nullptr);
  // The same with an image already JPEG-encoded (e.g. on another thread).
  void writeFrameEncoded(const PeopleFrame& keypoints, const PeopleFrame* truth,
                         const std::vector<unsigned char>& jpeg);

  std::int64_t framesWritten() const { return frames_; }
  // Where another file of the session (e.g. an imported video) is to be written before finish(), so that it
  // is swapped in with the rest: the folder itself, or its staging folder when a session is replaced.
  std::string partPath(const std::string& name) const;
  // Sets frame_count and frames_kind, writes session.yaml and, when replacing a session, swaps the new parts
  // in (the old ones removed, session.yaml last). Returns the path of the folder.
  std::string finish(SessionInfo info);

 private:
  void writeKeypoints(const PeopleFrame& keypoints, const PeopleFrame* truth);
  std::string folder_;
  std::string staging_;  // where the parts are written: folder_, or folder_/.session.tmp when replacing
  SessionWriterOptions options_;
  std::int64_t frames_ = 0;
  bool finished_ = false;
};

// Encodes a BGR image as JPEG; throws InputError for an empty or non-8-bit image.
std::vector<unsigned char> encodeJpeg(const cv::Mat& bgr, int quality);
// Writes bytes atomically (temporary file + rename); throws FormatError on failure.
void writeFileAtomic(const std::string& path, const std::vector<unsigned char>& bytes);

}  // namespace diffusion_facilitator
