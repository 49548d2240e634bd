#include "daemon/telemetry/telemetry_recorder.hpp"

#include <gtest/gtest.h>


#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "daemon/session/rwa/rwa_telemetry.hpp"
#include "daemon/telemetry/events_log.hpp"
#include "timing/clock.hpp"

#include "support/scratch_dir.hpp"

namespace hilstation::daemon {
namespace {

using namespace std::chrono_literals;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, ',');) {
    fields.push_back(f);
  }
  return fields;
}

RwaTelemetry make_record(std::uint64_t i) {
  const double k = static_cast<double>(i);
  RwaTelemetry r;
  r.t_s = k * 0.01;
  r.q_BL = {0.1, -0.2, 0.3, 0.9};
  r.euler321_deg = {k / 3.0, -k / 7.0, 1e-300};
  r.omega_e_B_rad_s = {0.1, 0.2, 0.3};
  r.sigma_B_rad_s = {-1.5, 2.5, 1.0 / 3.0};
  r.rho = 0.25 + k;
  r.torque_B_Nm = {1e-3, -2e-3, 3e-3};
  r.wheel_count = 3;
  r.voltage_cmd_V = {1.0, -2.0, 3.5, 77.0};
  r.wheel_speed_rad_s = {100.0 + k, -50.0, 0.0, 77.0};
  r.reaction_torque_Nm = {0.01, 0.02, -0.03, 77.0};
  r.fault_flags = static_cast<std::uint32_t>(i % 4);
  r.status_flags = 0;
  r.wake_latency_us = 12.5;
  r.exec_time_us = 40.0;
  r.overruns = i / 100;
  r.link_rx_frames = i;
  return r;
}

RecorderOptions options_for(const test::ScratchDir& dir) {
  RecorderOptions o;
  o.csv_path = dir / "telemetry.csv";
  o.channel_count = 3;
  return o;
}

TEST(RwaTelemetryRecorder, HeaderNamesUnitsAndOnlyTheConfiguredWheels) {
  const auto header = split(RwaTelemetryRecorder::csv_header(3));
  ASSERT_FALSE(header.empty());
  EXPECT_EQ(header.front(), "t_s");
  const std::string joined = RwaTelemetryRecorder::csv_header(3);
  for (const char* column :
       {"q1", "q4", "euler_x_deg", "euler_z_deg", "omega_e_y_rad_s", "sigma_z_rad_s", "rho",
        "torque_B_x_Nm", "voltage_cmd_1_V", "voltage_cmd_3_V", "wheel_speed_2_rad_s",
        "reaction_torque_3_Nm", "fault_flags", "status_flags", "wake_latency_us", "exec_time_us",
        "overruns", "link_rx_frames\n"}) {
    EXPECT_NE(joined.find(column), std::string::npos) << column;
  }
  EXPECT_EQ(joined.find("voltage_cmd_4_V"), std::string::npos);
  // 1 + 4 + 3 * 3 + 1 + 3 + 3 wheels * 3 + 6 columns.
  EXPECT_EQ(header.size(), 33U);
  EXPECT_EQ(split(RwaTelemetryRecorder::csv_header(4)).size(), 36U);

  std::string row;
  RwaTelemetryRecorder::append_csv_row(row, make_record(1), 3);
  EXPECT_EQ(split(row).size(), header.size());
}

TEST(RwaTelemetryRecorder, SynchronousWithoutCsvKeepsEveryRecordAndWritesNoFile) {
  test::ScratchDir dir("telemetry_recorder_test");
  // Far more than the queue would hold: a synchronous recorder handles each push at once.
  constexpr std::uint64_t kRecords = 20000;
  RecorderOptions o = options_for(dir);
  o.csv_path.clear();
  o.synchronous = true;
  o.expected_records = kRecords;
  timing::ManualClock clock;
  EventsLog events(dir / "events.log", clock);
  o.events = &events;
  RwaTelemetryRecorder recorder(o);
  recorder.start();
  for (std::uint64_t i = 0; i < kRecords; ++i) {
    ASSERT_TRUE(recorder.try_push(make_record(i)));
  }
  ASSERT_TRUE(recorder.post_event({.t_s = 1.0, .text = "an event", .value = 2.0}));
  recorder.stop();
  EXPECT_FALSE(std::filesystem::exists(dir / "telemetry.csv"));
  const auto& kept = recorder.records();
  ASSERT_EQ(kept.size(), kRecords);
  EXPECT_EQ(kept.back().t_s, make_record(kRecords - 1).t_s);
  const RecorderStats stats = recorder.stats();
  EXPECT_EQ(stats.pushed, kRecords);
  EXPECT_EQ(stats.dropped, 0U);
  EXPECT_EQ(stats.written, 0U);
  const std::string log = test::read_text(dir / "events.log");
  EXPECT_NE(log.find("an event (2)"), std::string::npos) << log;
  EXPECT_NE(log.find("20000 records kept, no telemetry.csv"), std::string::npos) << log;
}

TEST(RwaTelemetryRecorder, WritesEveryPushedRecordInOrderAndKeepsThem) {
  test::ScratchDir dir("telemetry_recorder_test");
  constexpr std::uint64_t kRecords = 1000;
  RwaTelemetryRecorder recorder(options_for(dir));
  recorder.start();
  for (std::uint64_t i = 0; i < kRecords; ++i) {
    ASSERT_TRUE(recorder.try_push(make_record(i)));
  }
  recorder.stop();

  const auto lines = test::read_lines(dir / "telemetry.csv");
  ASSERT_EQ(lines.size(), kRecords + 1);
  EXPECT_EQ(lines[0] + "\n", RwaTelemetryRecorder::csv_header(3));
  for (std::uint64_t i = 0; i < kRecords; ++i) {
    const auto fields = split(lines[i + 1]);
    ASSERT_EQ(fields.size(), 33U) << lines[i + 1];
    const RwaTelemetry expected = make_record(i);
    // Doubles read back exactly (shortest round-trip form).
    EXPECT_EQ(std::strtod(fields[0].c_str(), nullptr), expected.t_s);
    EXPECT_EQ(std::strtod(fields[5].c_str(), nullptr), expected.euler321_deg[0]);
    EXPECT_EQ(std::strtod(fields[7].c_str(), nullptr), 1e-300);
    EXPECT_EQ(std::strtod(fields[13].c_str(), nullptr), 1.0 / 3.0);
    EXPECT_EQ(std::strtod(fields[15].c_str(), nullptr), 1e-3);  // torque_B_x_Nm
    EXPECT_EQ(std::strtod(fields[18].c_str(), nullptr), 1.0);   // voltage_cmd_1_V
    EXPECT_EQ(std::strtod(fields[21].c_str(), nullptr), 100.0 + static_cast<double>(i));
    EXPECT_EQ(fields[27], std::to_string(i % 4));  // fault_flags
    EXPECT_EQ(fields[32], std::to_string(i));      // link_rx_frames
  }

  const RecorderStats stats = recorder.stats();
  EXPECT_EQ(stats.pushed, kRecords);
  EXPECT_EQ(stats.written, kRecords);
  EXPECT_EQ(stats.dropped, 0U);
  EXPECT_EQ(stats.write_errors, 0U);
  EXPECT_GE(stats.fsyncs, 1U);
  const auto& kept = recorder.records();
  ASSERT_EQ(kept.size(), kRecords);
  for (std::uint64_t i = 0; i < kRecords; ++i) {
    EXPECT_EQ(kept[i].t_s, make_record(i).t_s);
  }
}

TEST(RwaTelemetryRecorder, RecordsWhileTheProducerPushesConcurrently) {
  test::ScratchDir dir("telemetry_recorder_test");
  RecorderOptions o = options_for(dir);
  o.queue_capacity = 64;
  o.poll_interval = 1ms;
  RwaTelemetryRecorder recorder(o);
  recorder.start();
  constexpr std::uint64_t kRecords = 20000;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kRecords; ++i) {
      (void)recorder.try_push(make_record(i));  // a full queue drops, never blocks
      if (i % 32 == 0) {
        std::this_thread::sleep_for(100us);
      }
    }
  });
  producer.join();
  recorder.stop();

  const RecorderStats stats = recorder.stats();
  EXPECT_EQ(stats.pushed + stats.dropped, kRecords);
  EXPECT_EQ(stats.written, stats.pushed);
  const auto lines = test::read_lines(dir / "telemetry.csv");
  ASSERT_EQ(lines.size(), stats.pushed + 1);
  double previous = -1.0;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const double t = std::strtod(split(lines[i])[0].c_str(), nullptr);
    ASSERT_GT(t, previous) << "row " << i;
    previous = t;
  }
  EXPECT_EQ(recorder.records().size(), stats.pushed);
}

TEST(RwaTelemetryRecorder, StopDrainsEverythingStillQueued) {
  test::ScratchDir dir("telemetry_recorder_test");
  RecorderOptions o = options_for(dir);
  o.poll_interval = 10s;  // the thread would not wake by itself during the test
  RwaTelemetryRecorder recorder(o);
  recorder.start();
  for (std::uint64_t i = 0; i < 500; ++i) {
    ASSERT_TRUE(recorder.try_push(make_record(i)));
  }
  recorder.stop();  // returns promptly: stop() wakes the thread
  EXPECT_EQ(test::read_lines(dir / "telemetry.csv").size(), 501U);
  EXPECT_EQ(recorder.stats().written, 500U);
  recorder.stop();  // idempotent
}

TEST(RwaTelemetryRecorder, CountsDropsWhenTheQueueIsFullAndLogsThem) {
  test::ScratchDir dir("telemetry_recorder_test");
  timing::ManualClock clock;
  EventsLog events(dir / "events.log", clock);
  RecorderOptions o = options_for(dir);
  o.queue_capacity = 8;
  o.events = &events;
  RwaTelemetryRecorder recorder(o);  // not started: nothing drains
  int accepted = 0;
  for (std::uint64_t i = 0; i < 20; ++i) {
    accepted += recorder.try_push(make_record(i)) ? 1 : 0;
  }
  EXPECT_EQ(accepted, 8);
  EXPECT_EQ(recorder.stats().dropped, 12U);
  recorder.stop();
  EXPECT_EQ(recorder.stats().written, 8U);
  EXPECT_EQ(test::read_lines(dir / "telemetry.csv").size(), 9U);

  bool logged = false;
  for (const auto& line : test::read_lines(dir / "events.log")) {
    logged |=
        line.find("WARN recorder: telemetry queue full: 12 records dropped") != std::string::npos;
  }
  EXPECT_TRUE(logged);
}

TEST(RwaTelemetryRecorder, RowsReachTheFileWhileRunningSoKillLosesAtMostASecond) {
  test::ScratchDir dir("telemetry_recorder_test");
  RwaTelemetryRecorder recorder(options_for(dir));
  recorder.start();
  for (std::uint64_t i = 0; i < 10; ++i) {
    ASSERT_TRUE(recorder.try_push(make_record(i)));
  }
  // Without stop(): the rows must be visible to another reader (handed to the OS) within 1 s.
  const auto deadline = std::chrono::steady_clock::now() + 1s;
  std::size_t lines = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    lines = test::read_lines(dir / "telemetry.csv").size();
    if (lines == 11) {
      break;
    }
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(lines, 11U);
  recorder.stop();
}

TEST(RwaTelemetryRecorder, LogsFaultAndStatusChangesFromTheFlags) {
  test::ScratchDir dir("telemetry_recorder_test");
  timing::ManualClock clock;
  EventsLog events(dir / "events.log", clock);
  RecorderOptions o = options_for(dir);
  o.events = &events;
  o.fault_labels = {"wheel2:dead@1"};
  RwaTelemetryRecorder recorder(o);
  recorder.start();
  const std::uint32_t faults[] = {0, 1, 1, 0, 0, 0};
  const std::uint32_t status[] = {0,
                                  0,
                                  rwa_status::kVoltageLimited,
                                  0,
                                  rwa_status::kVoltageLimited | rwa_status::kSafeStop,
                                  rwa_status::kSafeStop};
  for (std::uint64_t i = 0; i < 6; ++i) {
    RwaTelemetry r = make_record(i);
    r.t_s = static_cast<double>(i);
    r.fault_flags = faults[i];
    r.status_flags = status[i];
    ASSERT_TRUE(recorder.try_push(r));
  }
  ASSERT_TRUE(recorder.post_event({.t_s = 2.5,
                                   .level = EventLevel::Warn,
                                   .text = "link degraded, missed replies",
                                   .value = 3.0}));
  recorder.stop();

  const auto lines = test::read_lines(dir / "events.log");
  const auto has = [&](const std::string& text) {
    for (const auto& line : lines) {
      if (line.find(text) != std::string::npos) {
        return true;
      }
    }
    return false;
  };
  EXPECT_TRUE(has("t=1.000000 WARN fault: fault 0 (wheel2:dead@1) activated"));
  EXPECT_TRUE(has("t=3.000000 INFO fault: fault 0 (wheel2:dead@1) cleared"));
  EXPECT_TRUE(has("t=4.000000 WARN status: safe stop began"));
  EXPECT_TRUE(has("t=2.000000 INFO status: voltage limit: first occurrence"));
  EXPECT_TRUE(has("voltage limit: 2 episodes, first at 2.000 s, 2.000 s in total"));
  EXPECT_TRUE(has("t=2.500000 WARN session: link degraded, missed replies (3)"));
  EXPECT_TRUE(has("INFO recorder: 6 records written to telemetry.csv, 0 dropped"));
}

TEST(RwaTelemetryRecorder, ThinsTheKeptRecordsPastTheCapButWritesThemAll) {
  test::ScratchDir dir("telemetry_recorder_test");
  RecorderOptions o = options_for(dir);
  o.max_kept_records = 100;
  o.queue_capacity = 2000;
  RwaTelemetryRecorder recorder(o);
  constexpr std::uint64_t kRecords = 1001;
  for (std::uint64_t i = 0; i < kRecords; ++i) {
    ASSERT_TRUE(recorder.try_push(make_record(i)));
  }
  recorder.start();
  recorder.stop();
  EXPECT_EQ(recorder.stats().written, kRecords);
  const auto stride = recorder.stats().kept_stride;
  EXPECT_EQ(stride, 16U);  // 1001 records into at most 100: every 16th (63), plus the last
  const auto kept = recorder.take_records();
  ASSERT_EQ(kept.size(), 64U);
  for (std::size_t j = 0; j + 1 < kept.size(); ++j) {
    EXPECT_EQ(kept[j].link_rx_frames, j * stride);
  }
  EXPECT_EQ(kept.back().link_rx_frames, kRecords - 1);
}

TEST(RwaTelemetryRecorder, ThrowsNamingTheFileWhenItCannotBeOpened) {
  RecorderOptions o;
  o.csv_path = "/nonexistent-dir/telemetry.csv";
  try {
    RwaTelemetryRecorder recorder(o);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/telemetry.csv"), std::string::npos);
  }
}

}  // namespace
}  // namespace hilstation::daemon
