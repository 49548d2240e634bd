// The capture thread against a real MJPG .avi written here: every frame counted, only the newest
// handed out, the rest counted as dropped, the end of the file reported with its reason.

#include "vision/frame_capture.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <thread>

#include "support/scratch_dir.hpp"

namespace hilstation::vision {
namespace {

using namespace std::chrono_literals;

constexpr int kFrames = 12;

// Frame i is uniformly 20 * (i + 1) DN, so a decoded frame says which one it is.
std::string write_video(const test::ScratchDir& dir) {
  const std::string path = (dir / "clip.avi").string();
  cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0, {160, 120}, true);
  if (!writer.isOpened()) throw std::runtime_error("cannot write " + path);
  for (int i = 0; i < kFrames; ++i) writer.write(cv::Mat(120, 160, CV_8UC3, cv::Scalar::all(20 * (i + 1))));
  return path;
}

CaptureStats wait_until_done(const FrameCapture& capture) {
  for (int i = 0; i < 500; ++i) {
    const CaptureStats s = capture.stats();
    if (s.state != CaptureState::running && s.state != CaptureState::stalled) return s;
    std::this_thread::sleep_for(10ms);
  }
  return capture.stats();
}

TEST(FrameCapture, KeepsOnlyTheNewestFrameAndCountsTheOverwrittenOnes) {
  const test::ScratchDir dir;
  FrameCapture capture(write_video(dir));
  const CaptureStats done = wait_until_done(capture);
  EXPECT_EQ(done.state, CaptureState::ended);
  EXPECT_NE(done.reason.find("after 12 frame(s)"), std::string::npos) << done.reason;
  EXPECT_EQ(done.frames, static_cast<std::uint64_t>(kFrames));
  EXPECT_EQ(done.dropped, static_cast<std::uint64_t>(kFrames - 1));  // nobody took any before
  CapturedFrame frame;
  ASSERT_TRUE(capture.latest(frame));
  EXPECT_EQ(frame.index, static_cast<std::uint64_t>(kFrames));
  EXPECT_NEAR(cv::mean(frame.image)[0], 20.0 * kFrames, 3.0);  // MJPG is lossy
  EXPECT_LE(frame.captured_at, std::chrono::steady_clock::now());
  EXPECT_FALSE(capture.latest(frame));  // nothing newer
  EXPECT_EQ(frame.index, static_cast<std::uint64_t>(kFrames));
}

TEST(FrameCapture, AConsumerTakingEveryFrameSeesIncreasingIndicesAndTimes) {
  const test::ScratchDir dir;
  FrameCapture capture(write_video(dir));
  CapturedFrame frame, previous;
  std::uint64_t taken = 0;
  while (true) {
    if (capture.latest(frame)) {
      if (taken++ > 0) {
        EXPECT_GT(frame.index, previous.index);
        EXPECT_GE(frame.captured_at, previous.captured_at);
      }
      previous.index = frame.index;
      previous.captured_at = frame.captured_at;
    } else if (capture.stats().state == CaptureState::ended) {
      if (!capture.latest(frame)) break;
      ++taken;
    }
  }
  const CaptureStats s = capture.stats();
  EXPECT_EQ(taken + s.dropped, s.frames);  // every frame was either taken or dropped
}

TEST(FrameCapture, UnopenableSourceIsAPreciseError) {
  const test::ScratchDir dir;
  const auto not_video = dir.write("notes.avi", "this is not a video");
  try {
    FrameCapture capture(not_video.string());
    FAIL() << "opened a text file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("notes.avi"), std::string::npos);
  }
  EXPECT_THROW(FrameCapture((dir / "absent.avi").string()), std::runtime_error);
}

}  // namespace
}  // namespace hilstation::vision
