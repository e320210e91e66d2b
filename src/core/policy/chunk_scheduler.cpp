#include "diffusion_facilitator/core/policy/chunk_scheduler.h"

#include <chrono>
#include <utility>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

DecisionThread parseDecisionThread(const std::string& name, const std::string& what) {
  if (name == "inline") return DecisionThread::kInline;
  if (name == "worker") return DecisionThread::kWorker;
  throw ConfigError(what + " must be inline or worker, got '" + name + "'");
}

std::string decisionThreadName(DecisionThread thread) {
  return thread == DecisionThread::kWorker ? "worker" : "inline";
}

ChunkScheduler::ChunkScheduler(Decide decide, int execute_steps, DecisionThread thread)
    : decide_(std::move(decide)), thread_(thread), horizon_(execute_steps) {
  if (!decide_) throw ConfigError("ChunkScheduler needs a decision function");
  if (thread_ == DecisionThread::kWorker) worker_ = std::thread([this] { workerLoop(); });
}

ChunkScheduler::~ChunkScheduler() {
  if (!worker_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  worker_.join();
}

ChunkScheduler::Result ChunkScheduler::run(Job job) {
  Result r;
  r.generation = job.generation;
  r.frame = job.frame;
  const auto start = std::chrono::steady_clock::now();
  try {
    r.chunk = decide_(job.observation);
  } catch (...) {
    r.error = std::current_exception();
  }
  r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return r;
}

void ChunkScheduler::workerLoop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stop_ || job_.has_value(); });
    if (stop_) return;
    Job job = std::move(*job_);
    job_.reset();
    lock.unlock();
    Result r = run(std::move(job));
    lock.lock();
    result_ = std::move(r);  // a result nobody collected (after a reset) is simply replaced
    wake_.notify_all();
  }
}

void ChunkScheduler::submit(PolicyObservation observation) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = Job{generation_, frame_, std::move(observation)};
  }
  in_flight_ = true;
  wake_.notify_all();
}

std::optional<ChunkScheduler::Result> ChunkScheduler::collect(bool wait) {
  std::unique_lock<std::mutex> lock(mutex_);
  const auto ready = [this] {
    if (result_ && result_->generation != generation_) result_.reset();  // decided before a reset
    return result_.has_value();
  };
  if (wait)
    wake_.wait(lock, ready);
  else if (!ready())
    return std::nullopt;
  std::optional<Result> r = std::move(result_);
  result_.reset();
  in_flight_ = false;
  return r;
}

void ChunkScheduler::enter(Result result, ScheduledStep& out) {
  if (result.error) std::rethrow_exception(result.error);
  const int lag = static_cast<int>(frame_ - result.frame);
  // The chunk's first `lag` steps were meant for frames that have passed; execution joins it where it stands.
  horizon_.start(std::move(*result.chunk), lag);
  out.decided = true;
  out.lag_frames = lag;
  out.decision_ms = result.ms;
}

ScheduledStep ChunkScheduler::step(const std::function<PolicyObservation()>& observe) {
  ScheduledStep out;
  if (thread_ == DecisionThread::kInline) {
    if (horizon_.needsDecision()) {
      Job job{generation_, frame_, observe()};
      enter(run(std::move(job)), out);
    }
  } else {
    if (in_flight_) {
      if (std::optional<Result> r = collect(false)) enter(std::move(*r), out);
    }
    if (horizon_.needsDecision() && !in_flight_) submit(observe());
    if (horizon_.stepsLeft() == 0) {
      // Nothing left to execute: this frame has to wait (the first chunk, or a decision slower than the
      // chunk's spare steps).
      out.waited = true;
      enter(std::move(*collect(true)), out);
    }
  }
  out.remaining = horizon_.remaining();
  horizon_.advance();
  ++frame_;
  return out;
}

void ChunkScheduler::reset() {
  horizon_.reset();
  frame_ = 0;
  in_flight_ = false;
  std::lock_guard<std::mutex> lock(mutex_);
  ++generation_;
  job_.reset();
  result_.reset();
}

}  // namespace diffusion_facilitator
