// OpenPose `--write_json` files (format version 1.3): one `<name>_keypoints.json` per frame.
#pragma once

#include <string>
#include <vector>

#include "diffusion_facilitator/core/pose/keypoint.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {

// Parses one OpenPose JSON document. `format` says what pose_keypoints_2d holds (BODY_25 or COCO-18);
// the result is BODY_25. person_id, when it is a non-negative number, becomes Person::id. Absent face/hand
// arrays and an empty `people` list are fine. Throws FormatError naming `source_name` and what is wrong
// (not JSON, a number a double cannot hold, pose_keypoints_2d not a multiple of 3 numbers, ...). Keypoint
// numbers are kept as written, a confidence of 0 meaning missing: their plausibility depends on the frame
// and is checked by the reader that knows it (Session::open, with checkRecordedKeypoint).
PeopleFrame parseOpenPoseJson(const std::string& text, const std::string& source_name,
                              KeypointFormat format = KeypointFormat::kBody25);
std::string toOpenPoseJson(const PeopleFrame& frame);

PeopleFrame readOpenPoseJsonFile(const std::string& path, KeypointFormat format = KeypointFormat::kBody25);
// Writes atomically (temporary file + rename), so a reader never sees half a file.
void writeOpenPoseJsonFile(const std::string& path, const PeopleFrame& frame);

// The `*_keypoints.json` files of a folder in frame order (sorted by name, which OpenPose zero-pads).
// Throws FormatError if the folder does not exist.
std::vector<std::string> listOpenPoseJsonFiles(const std::string& folder);
// Reads a whole folder; frame_index is the position in the sorted list.
std::vector<PeopleFrame> readOpenPoseJsonFolder(const std::string& folder,
                                                KeypointFormat format = KeypointFormat::kBody25);
// Writes `<prefix>_<12-digit index>_keypoints.json` per frame, creating the folder.
void writeOpenPoseJsonFolder(const std::string& folder, const std::vector<PeopleFrame>& frames,
                             const std::string& prefix = "frame");
std::string openPoseJsonFileName(const std::string& prefix, long long index);

}  // namespace diffusion_facilitator
