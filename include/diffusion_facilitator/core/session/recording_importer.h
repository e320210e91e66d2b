// Imports a real recording, a video plus a folder of OpenPose `--write_json` files (one per video frame),
// into the session form of session.h, so that session_stats, dataset building and bag writing treat it like
// a simulated session.
#pragma once

#include <string>

#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/session/session.h"

namespace diffusion_facilitator {

struct RecordingImportOptions {
  std::string name;   // default: the output folder's name
  std::string style;  // teacher, musician, music_teacher or "" (unknown)
  KeypointFormat format = KeypointFormat::kBody25;
  // Who the facilitator is: a person_id of the files (when OpenPose ran with tracking), or else the
  // track sitting nearest this azimuth (degrees, 0 = image centre). One of the two is required unless the
  // files carry roles.
  int facilitator_id = -1;
  double facilitator_azimuth_deg = 1e9;  // unset
  double fps = 0.0;                      // 0: the video's own rate
  bool overwrite = false;
  double max_track_jump_px = 150.0;  // untracked files: a person moving further than this is a new track
};

// Checks everything before writing: the video opens and its frames are counted by reading them, every JSON
// file parses (a truncated one is a FormatError naming it), and there is exactly one JSON file per video
// frame (otherwise a FormatError giving both counts). Untracked people (person_id -1) get stable ids by
// frame-to-frame matching. The video is copied into the session folder. Returns the written metadata.
SessionInfo importRecording(const std::string& video_path, const std::string& json_folder,
                            const std::string& out_folder, const RecordingImportOptions& options);

}  // namespace diffusion_facilitator
