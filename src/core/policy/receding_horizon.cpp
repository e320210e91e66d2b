#include "diffusion_facilitator/core/policy/receding_horizon.h"

#include <algorithm>
#include <string>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

RecedingHorizon::RecedingHorizon(int execute_steps) : execute_steps_(execute_steps) {
  if (execute_steps < 1) throw ConfigError("execute_steps must be >= 1, got " + std::to_string(execute_steps));
}

bool RecedingHorizon::needsDecision() const {
  return !chunk_ || executed_ >= execute_steps_ || executed_ >= chunk_->steps();
}

void RecedingHorizon::start(PolicyPrediction chunk, int passed) {
  if (chunk.steps() < 1) throw InputError("a chunk needs at least one step");
  if (passed < 0) throw InputError("a chunk cannot start " + std::to_string(-passed) + " steps in the future");
  executed_ = std::min(passed, chunk.steps());
  chunk_ = std::move(chunk);
}

int RecedingHorizon::stepsLeft() const { return chunk_ ? chunk_->steps() - executed_ : 0; }

PolicyPrediction RecedingHorizon::remaining() const {
  if (!chunk_) throw InputError("no chunk is being executed");
  const int rows = chunk_->steps() - executed_;
  if (rows < 1) throw InputError("the chunk is fully executed");
  PolicyPrediction p;
  p.joints = chunk_->joints;
  p.dx = chunk_->dx.bottomRows(rows);
  p.dy = chunk_->dy.bottomRows(rows);
  if (executed_ > 0) {
    // Displacements are from the pose at the decision; now the plan stands at step executed_ - 1.
    p.dx.rowwise() -= chunk_->dx.row(executed_ - 1);
    p.dy.rowwise() -= chunk_->dy.row(executed_ - 1);
  }
  return p;
}

void RecedingHorizon::advance() {
  if (chunk_) ++executed_;
}

void RecedingHorizon::reset() {
  chunk_.reset();
  executed_ = 0;
}

}  // namespace diffusion_facilitator
