// Receding-horizon execution of action chunks (as in Diffusion Policy): a decision predicts H steps, the
// first k = execute_steps of them are executed one per frame, then the policy decides again from a fresh
// observation. Between decisions no network runs, which is what makes a chunked policy cheap per frame.
#pragma once

#include <optional>

#include "diffusion_facilitator/core/policy/facilitator_policy.h"

namespace diffusion_facilitator {

class RecedingHorizon {
 public:
  // Throws ConfigError unless execute_steps >= 1.
  explicit RecedingHorizon(int execute_steps);
  // No chunk yet, or execute_steps of the current one are done (or it has no steps left).
  bool needsDecision() const;
  // Starts executing `chunk` from its first step, or from step `passed` when the frames of its first `passed`
  // steps are already over (a decision made on a worker thread while the previous chunk went on). Throws
  // InputError for a chunk without steps or a negative `passed`; `passed` >= its steps leaves nothing to execute.
  void start(PolicyPrediction chunk, int passed = 0);
  // Steps of the current chunk not executed yet (0 without a chunk).
  int stepsLeft() const;
  // The rest of the current chunk from where execution stands, re-based to the pose the plan expected
  // now: row s is the displacement from now to s + 1 frames ahead. Throws InputError without a chunk.
  PolicyPrediction remaining() const;
  // One frame passed: the next step of the chunk is executed.
  void advance();
  int executed() const { return executed_; }
  void reset();

 private:
  int execute_steps_;
  std::optional<PolicyPrediction> chunk_;
  int executed_ = 0;
};

}  // namespace diffusion_facilitator
