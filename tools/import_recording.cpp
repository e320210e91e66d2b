// Imports a real recording (a video + a folder of OpenPose JSON, one file per frame) as a session folder.
//   import_recording --video V.mp4 --keypoints JSON_DIR --out SESSION
//                    (--facilitator-id ID | --facilitator-azimuth DEG) [--style teacher] [--format BODY_25]
//                    [--fps 29.97] [--name NAME] [--overwrite]
// `import_recording --help` lists every option.
#include <climits>
#include <cmath>
#include <iostream>
#include <string>

#include "diffusion_facilitator/core/config/command_line.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/session/displacement_stats.h"
#include "diffusion_facilitator/core/session/recording_importer.h"

using namespace diffusion_facilitator;

namespace {

int importRecordingTool(int argc, char** argv) {
  CommandLine cli("import_recording",
                  "Imports a real recording (a video + a folder of OpenPose JSON, one file per frame) as a session\n"
                  "folder. Who the facilitator is: --facilitator-id ID (a person_id of the files) or\n"
                  "--facilitator-azimuth DEG (the track sitting nearest it); one of the two is required unless\n"
                  "the files carry roles.",
                  {{"video", "the recording's video file", ""},
                   {"keypoints", "folder of OpenPose --write_json files, one per video frame", ""},
                   {"out", "session folder to write", ""},
                   {"facilitator-id", "person_id of the facilitator in the files", ""},
                   {"facilitator-azimuth",
                    "the facilitator is the track nearest this azimuth (degrees, 0 = image "
                    "centre)",
                    ""},
                   {"style", "teacher, musician or music_teacher (default: none, i.e. unknown)", ""},
                   {"format", "keypoint format of the files: BODY_25, COCO-18, COCO-17 or REP-155", "BODY_25"},
                   {"fps", "frame rate of the session (default: the video's own rate)", ""},
                   {"name", "session name (default: the --out folder's name)", ""},
                   {"overwrite", "replace a session already in the --out folder", "", true}});
  cli.withoutConfig();
  if (!cli.parse(argc, argv)) return 0;
  const std::string video = cli.require("video");
  const std::string json = cli.require("keypoints");
  const std::string out = cli.require("out");
  RecordingImportOptions o;
  if (cli.has("facilitator-id")) {
    const long id = cli.getInt("facilitator-id");
    if (id < INT_MIN || id > INT_MAX)
      throw UsageError("option --facilitator-id: " + cli.get("facilitator-id") + " is out of range");
    o.facilitator_id = static_cast<int>(id);
  }
  if (cli.has("facilitator-azimuth")) {
    o.facilitator_azimuth_deg = cli.getDouble("facilitator-azimuth");
    if (!std::isfinite(o.facilitator_azimuth_deg) || std::abs(o.facilitator_azimuth_deg) > 360.0)
      throw UsageError("option --facilitator-azimuth: degrees in [-360, 360], got " + cli.get("facilitator-azimuth"));
  }
  o.style = cli.get("style");
  try {
    o.format = parseKeypointFormat(cli.get("format"));
  } catch (const ConfigError& e) {
    throw UsageError(std::string("option --format: ") + e.what());
  }
  if (cli.has("fps")) o.fps = cli.getDouble("fps");
  o.name = cli.get("name");
  o.overwrite = cli.flag("overwrite");

  const SessionInfo info = importRecording(video, json, out, o);
  std::cout << "imported " << info.frame_count << " frames (" << info.image_width << "x" << info.image_height << " at "
            << info.fps << " fps) into " << out << "; facilitator id " << info.facilitator_id << ", "
            << info.seats.size() << " seats\n";
  const DisplacementStats s = facilitatorDisplacementStats(Session::open(out));
  std::cout << "facilitator right wrist displacement (px/frame): mean " << s.mean << " std " << s.stddev << " range "
            << s.range() << " over " << s.pairs << " frame pairs\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return runTool("import_recording", importRecordingTool, argc, argv); }
