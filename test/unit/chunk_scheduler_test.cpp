// Decisions inline and on a worker thread: when they are due, which chunk a frame executes while one is in
// flight, where a late chunk is entered, and what happens to errors and to decisions made before a reset.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/policy/chunk_scheduler.h"

using namespace diffusion_facilitator;

namespace {

// A fake policy whose n-th chunk (n = 1, 2, ...) moves joint 0 by n px per step, so the step a frame executes
// (row 0 of the rest of the chunk, re-based) names the chunk. Decisions after the first can be held at a gate.
class GatedPolicy {
 public:
  explicit GatedPolicy(int horizon) : horizon_(horizon) {}

  PolicyPrediction decide(const PolicyObservation& observation) {
    const int n = ++calls_;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      observed_frames_.push_back(observation.current().people.frame_index);
      if (n > 1) open_.wait(lock, [this] { return !closed_; });
    }
    if (n == fail_call_) throw InputError("decision failed on purpose");
    PolicyPrediction p = zeroPrediction({4}, horizon_);
    for (int s = 0; s < horizon_; ++s) p.dx(s, 0) = static_cast<float>(n * (s + 1));
    return p;
  }
  void close() {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
  }
  void open() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closed_ = false;
    }
    open_.notify_all();
  }
  int calls() const { return calls_; }
  // The frame each decision was asked from, in order (a decision may be running on the worker meanwhile).
  std::vector<std::int64_t> observedFrames() {
    std::lock_guard<std::mutex> lock(mutex_);
    return observed_frames_;
  }
  int fail_call_ = 0;

 private:
  int horizon_;
  std::atomic<int> calls_{0};
  std::mutex mutex_;
  std::condition_variable open_;
  bool closed_ = false;
  std::vector<std::int64_t> observed_frames_;
};

struct Stream {
  std::int64_t frame = 0;
  int observed = 0;  // how often the scheduler asked for an observation
  ScheduledStep step(ChunkScheduler& s) {
    ScheduledStep out = s.step([this] {
      ++observed;
      PolicyObservation o;
      o.frames.resize(1);
      o.frames[0].people.frame_index = frame;
      return o;
    });
    ++frame;
    return out;
  }
};

float executedSlope(const ScheduledStep& s) { return s.remaining.dx(0, 0); }

}  // namespace

TEST(ChunkScheduler, InlineDecidesEveryKFramesAtTheFrameItIsDue) {
  GatedPolicy policy(8);
  ChunkScheduler s([&](const PolicyObservation& o) { return policy.decide(o); }, 3, DecisionThread::kInline);
  Stream stream;
  for (int f = 0; f < 9; ++f) {
    const ScheduledStep step = stream.step(s);
    EXPECT_EQ(step.decided, f % 3 == 0) << "frame " << f;
    EXPECT_EQ(step.lag_frames, 0);
    EXPECT_FALSE(step.waited);
    EXPECT_FLOAT_EQ(executedSlope(step), static_cast<float>(f / 3 + 1));
    EXPECT_EQ(step.remaining.steps(), 8 - f % 3);
  }
  EXPECT_EQ(stream.observed, 3);  // the observation is made only when a decision is due
  EXPECT_EQ(policy.observedFrames(), (std::vector<std::int64_t>{0, 3, 6}));
  EXPECT_EQ(decisionThreadName(s.thread()), "inline");
}

TEST(ChunkScheduler, WorkerKeepsExecutingTheOldChunkWhileDecidingAndEntersTheNewOneLate) {
  GatedPolicy policy(12);
  ChunkScheduler s([&](const PolicyObservation& o) { return policy.decide(o); }, 3, DecisionThread::kWorker);
  Stream stream;
  ScheduledStep first = stream.step(s);  // nothing to execute yet: the first frame waits for its chunk
  EXPECT_TRUE(first.waited);
  EXPECT_TRUE(first.decided);
  EXPECT_EQ(first.lag_frames, 0);
  EXPECT_FLOAT_EQ(executedSlope(first), 1.f);
  stream.step(s);
  stream.step(s);

  policy.close();  // the second decision (due at frame 3) is held
  for (int f = 3; f < 8; ++f) {
    const ScheduledStep step = stream.step(s);  // returns although the decision has not: no frame waits
    EXPECT_FALSE(step.waited);
    EXPECT_FALSE(step.decided);
    EXPECT_FLOAT_EQ(executedSlope(step), 1.f) << "frame " << f << " executes the first chunk past k";
    EXPECT_EQ(step.remaining.steps(), 12 - f);
  }
  EXPECT_EQ(stream.observed, 2);  // one decision in flight at a time
  policy.open();

  ScheduledStep entered;
  for (int f = 8; f < 13 && !entered.decided; ++f) entered = stream.step(s);  // frame 12 would wait
  ASSERT_TRUE(entered.decided);
  const std::int64_t now = stream.frame - 1;
  EXPECT_EQ(entered.lag_frames, now - 3);  // decided from frame 3's observation
  EXPECT_FLOAT_EQ(executedSlope(entered), 2.f);
  EXPECT_EQ(entered.remaining.steps(), 12 - entered.lag_frames);
  EXPECT_GE(entered.decision_ms, 0.0);
  const std::vector<std::int64_t> asked = policy.observedFrames();  // a third may have started since
  ASSERT_GE(asked.size(), 2u);
  EXPECT_EQ(asked[0], 0);
  EXPECT_EQ(asked[1], 3);
}

TEST(ChunkScheduler, WorkerWaitsOnlyWhenTheChunkRunsOut) {
  GatedPolicy policy(4);
  ChunkScheduler s([&](const PolicyObservation& o) { return policy.decide(o); }, 2, DecisionThread::kWorker);
  Stream stream;
  stream.step(s);
  stream.step(s);
  policy.close();
  EXPECT_FALSE(stream.step(s).waited);  // frame 2: decision due and handed over, step 2 of chunk 1
  EXPECT_FALSE(stream.step(s).waited);  // frame 3: the last step of chunk 1
  std::thread opener([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    policy.open();
  });
  const ScheduledStep late = stream.step(s);  // frame 4: nothing left, so it waits for the decision of frame 2
  opener.join();
  EXPECT_TRUE(late.waited);
  EXPECT_TRUE(late.decided);
  EXPECT_EQ(late.lag_frames, 2);
  EXPECT_EQ(late.remaining.steps(), 2);
  EXPECT_FLOAT_EQ(executedSlope(late), 2.f);
  EXPECT_GE(late.decision_ms, 40.0);
}

TEST(ChunkScheduler, AFailedDecisionIsRethrownOnceAndAskedAgain) {
  GatedPolicy policy(10);
  policy.fail_call_ = 2;
  ChunkScheduler s([&](const PolicyObservation& o) { return policy.decide(o); }, 2, DecisionThread::kWorker);
  Stream stream;
  stream.step(s);
  stream.step(s);
  int failures = 0;
  bool redecided = false;
  for (int f = 2; f < 30 && !redecided; ++f) {  // past chunk 1's end a frame waits for its successor
    try {
      const ScheduledStep step = stream.step(s);
      redecided = step.decided;
      // Chunk 1 goes on meanwhile; the chunk after the failure is decision 3.
      EXPECT_FLOAT_EQ(executedSlope(step), redecided ? 3.f : 1.f);
    } catch (const InputError& e) {
      ++failures;  // this frame gets no action; the chunk does not advance
      EXPECT_STREQ(e.what(), "decision failed on purpose");
    }
  }
  EXPECT_EQ(failures, 1);
  EXPECT_TRUE(redecided);

  ChunkScheduler inline_s([&](const PolicyObservation&) -> PolicyPrediction { throw InputError("no"); }, 2,
                          DecisionThread::kInline);
  EXPECT_THROW(Stream().step(inline_s), InputError);
}

TEST(ChunkScheduler, ADecisionInFlightAtAResetIsDiscarded) {
  GatedPolicy policy(10);
  ChunkScheduler s([&](const PolicyObservation& o) { return policy.decide(o); }, 2, DecisionThread::kWorker);
  Stream stream;
  stream.step(s);
  stream.step(s);
  policy.close();
  stream.step(s);  // frame 2 hands decision 2 over; it is held once the worker has started it
  while (policy.calls() < 2) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  s.reset();
  stream.frame = 0;
  std::thread opener([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    policy.open();
  });
  const ScheduledStep after = stream.step(s);  // a new stream: waits for its own first decision
  opener.join();
  EXPECT_TRUE(after.waited);
  EXPECT_EQ(after.lag_frames, 0);
  EXPECT_FLOAT_EQ(executedSlope(after), 3.f);  // decision 3, from the frame after the reset, not decision 2
  EXPECT_EQ(policy.observedFrames().back(), 0);
}

TEST(ChunkScheduler, RefusesBadSettings) {
  EXPECT_THROW(ChunkScheduler(nullptr, 2, DecisionThread::kInline), ConfigError);
  EXPECT_THROW(
      ChunkScheduler([](const PolicyObservation&) { return zeroPrediction({4}, 3); }, 0, DecisionThread::kWorker),
      ConfigError);
  EXPECT_EQ(parseDecisionThread("worker", "x"), DecisionThread::kWorker);
  EXPECT_THROW(parseDecisionThread("async", "parameter ~decisions"), ConfigError);
}
