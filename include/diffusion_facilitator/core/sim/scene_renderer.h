// Renders the raw 360-degree frames of a simulated session: a room with a round table around the camera,
// people drawn as shaded bodies, arms and heads (OpenCV primitives placed through the equirectangular
// projection), lighting that drifts and flickers, and sensor noise. JPEG compression is the writer's
// (SessionWriter / encodeJpeg), so the images carry its artefacts too.
#pragma once

#include <random>
#include <vector>

#include <opencv2/core.hpp>

#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/sim/body_model.h"
#include "diffusion_facilitator/core/sim/sim_config.h"
#include "diffusion_facilitator/core/sim/simulator.h"

namespace diffusion_facilitator {

class SceneRenderer {
 public:
  // Precomputes the room (a few hundred milliseconds at 1920x960) and the noise buffers. With
  // `config.facilitator` robot, the facilitator's seat (config.scene.seats, in the order of `seats`) is drawn
  // empty; throws InputError if config.scene.seats and `seats` then differ in number.
  SceneRenderer(const SimulatorConfig& config, const std::vector<BodyShape>& shapes,
                const std::vector<SeatFrame>& seats, std::uint64_t seed);

  // The BGR frame of `frame` (image_width x image_height, CV_8UC3). Throws InputError if the frame does not
  // hold one skeleton per seat (the robot's seat included, though nobody is drawn there).
  cv::Mat render(const SimFrame& frame);
  // The same into `out` (reused between calls, no allocation once sized).
  void render(const SimFrame& frame, cv::Mat& out);

  const cv::Mat& background() const { return background_; }

 private:
  void buildBackground();
  void drawPerson(cv::Mat& img, cv::Mat& above_table, std::size_t index, const Skeleton3D& sk, double gain);

  SimulatorConfig config_;
  EquirectGeometry geometry_;
  std::vector<BodyShape> shapes_;
  std::vector<SeatFrame> seats_;
  std::mt19937_64 rng_;
  cv::Mat background_;
  cv::Mat noise_pos_, noise_neg_;  // larger than a frame; a random window of them is added per frame
  int table_row_ = 0;              // first image row that is all table (the table hides what is behind)
  Eigen::Vector3d light_dir_;      // toward the main light (a window), camera frame
  double flicker_phase_ = 0.0;
  int empty_seat_ = -1;  // seat index drawn without a person (the robot's seat), -1 if none
};

}  // namespace diffusion_facilitator
