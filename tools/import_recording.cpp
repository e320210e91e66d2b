// Imports a real recording (a video + a folder of OpenPose JSON, one file per frame) as a session folder.
//   import_recording --video V.mp4 --keypoints JSON_DIR --out SESSION
//                    (--facilitator-id ID | --facilitator-azimuth DEG) [--style teacher] [--format BODY_25]
//                    [--fps 29.97] [--name NAME] [--overwrite]
#include <iostream>
#include <string>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/session/displacement_stats.h"
#include "diffusion_facilitator/core/session/recording_importer.h"

using namespace diffusion_facilitator;

int main(int argc, char** argv) {
  std::string video, json, out;
  RecordingImportOptions o;
  const char* usage =
      "usage: import_recording --video V.mp4 --keypoints JSON_DIR --out SESSION\n"
      "       (--facilitator-id ID | --facilitator-azimuth DEG) [--style teacher|musician|music_teacher]\n"
      "       [--format BODY_25|COCO-18] [--fps 29.97] [--name NAME] [--overwrite]\n";
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto next = [&]() -> std::string {
        if (i + 1 >= argc) throw ConfigError(a + " needs a value");
        return argv[++i];
      };
      if (a == "--video") video = next();
      else if (a == "--keypoints") json = next();
      else if (a == "--out") out = next();
      else if (a == "--facilitator-id") o.facilitator_id = std::stoi(next());
      else if (a == "--facilitator-azimuth") o.facilitator_azimuth_deg = std::stod(next());
      else if (a == "--style") o.style = next();
      else if (a == "--format") o.format = parseKeypointFormat(next());
      else if (a == "--fps") o.fps = std::stod(next());
      else if (a == "--name") o.name = next();
      else if (a == "--overwrite") o.overwrite = true;
      else if (a == "-h" || a == "--help") { std::cout << usage; return 0; }
      else throw ConfigError("unknown argument " + a);
    }
  } catch (const std::exception& e) {
    std::cerr << "import_recording: " << e.what() << "\n" << usage;
    return 2;
  }
  if (video.empty() || json.empty() || out.empty()) {
    std::cerr << usage;
    return 2;
  }
  try {
    const SessionInfo info = importRecording(video, json, out, o);
    std::cout << "imported " << info.frame_count << " frames (" << info.image_width << "x" << info.image_height << " at "
              << info.fps << " fps) into " << out << "; facilitator id " << info.facilitator_id << ", "
              << info.seats.size() << " seats\n";
    const DisplacementStats s = facilitatorDisplacementStats(Session::open(out));
    std::cout << "facilitator right wrist displacement (px/frame): mean " << s.mean << " std " << s.stddev << " range "
              << s.range() << " over " << s.pairs << " frame pairs\n";
    return 0;
  } catch (const Error& e) {
    std::cerr << "import_recording: " << e.what() << "\n";
    return 1;
  }
}
