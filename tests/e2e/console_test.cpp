// The live console end to end (docs/console.md): a real `hilstation run --emulate` session with
// its console on a free port, driven over HTTP, the WebSocket, `hilstation ctl` and UDP.

#include <gtest/gtest.h>

#include <sys/socket.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "support/console_client.hpp"
#include "support/daemon_process.hpp"
#include "support/scratch_dir.hpp"
#include "support/shell_command.hpp"

namespace hilstation::test {
namespace {

using nlohmann::json;
namespace http = console_net::http;

std::string slurp(const fs::path& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// An emulated RWA (or SAFE) session with its console on a free port.
struct LiveSession {
  LiveSession(const ScratchDir& dir, const std::string& config, double duration_s,
              std::vector<std::string> extra = {})
      : run_dir(dir.path() / "run"), stderr_file(dir.path() / "stderr.txt") {
    std::vector<std::string> args{"run", config, "--emulate", "--quiet", "--duration",
                                  std::to_string(duration_s), "--out", run_dir.string()};
    if (std::find(extra.begin(), extra.end(), "--listen") == extra.end()) {
      extra.insert(extra.end(), {"--listen", "127.0.0.1:0"});
    }
    args.insert(args.end(), extra.begin(), extra.end());
    daemon = std::make_unique<DaemonProcess>(args, stderr_file);
    port = wait_for_console_port(stderr_file, 20s);
    EXPECT_NE(port, 0) << slurp(stderr_file);
  }

  // Polls /api/status (with `query`, e.g. "?token=T") until the session runs at t_s or later.
  json wait_running(double t_s, const std::string& query = "", std::chrono::seconds timeout = 30s) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    json status;
    while (std::chrono::steady_clock::now() < deadline) {
      status = http_get(port, "/api/status" + query).json();
      if (status.is_object() && status.value("state", "") == "running" &&
          status.value("t_s", 0.0) >= t_s) {
        return status;
      }
      std::this_thread::sleep_for(100ms);
    }
    ADD_FAILURE() << "not running at " << t_s << " s: " << status.dump();
    return status;
  }

  std::string ctl(const std::string& words, int* exit_code) const {
    return run_shell(std::string(HILSTATION_BINARY) + " ctl --url http://127.0.0.1:" +
                         std::to_string(port) + " " + words + " 2>&1",
                     exit_code);
  }

  fs::path run_dir;
  fs::path stderr_file;
  std::unique_ptr<DaemonProcess> daemon;
  unsigned short port = 0;
};

const std::string kRwa = HILSTATION_SOURCE_DIR "/config/rwa_orthogonal3.toml";

TEST(Console, ServesTheDictionaryStatusAndTheWholeHistoryOfARunningSession) {
  const ScratchDir dir("console-api");
  LiveSession s(dir, kRwa, 6.0);
  ASSERT_NE(s.port, 0);
  const json status = s.wait_running(3.0);
  EXPECT_EQ(status["kind"], "rwa");
  EXPECT_EQ(status["config"], "rwa_orthogonal3");
  EXPECT_EQ(status["law"], "smc");
  EXPECT_EQ(status["controllability_rank"], 3);
  EXPECT_EQ(status["wheel_axes_B"].size(), 3u);
  EXPECT_GT(status["link"]["rx_frames"].get<int>(), 0);
  EXPECT_EQ(status["console"]["url"], "http://127.0.0.1:" + std::to_string(s.port) + "/");

  const json dict = http_get(s.port, "/api/dictionary").json();
  std::vector<std::string> keys;
  for (const auto& p : dict["points"]) keys.push_back(p["key"]);
  for (const char* key : {"attitude.euler_x_deg", "attitude.q4", "attitude.target_q1", "attitude.rho",
                          "wheel3.speed_rad_s", "wheel1.offset_V", "link.rtt_ms",
                          "loop.wake_latency_us", "faults.flags", "events"}) {
    EXPECT_NE(std::find(keys.begin(), keys.end(), key), keys.end()) << key;
  }
  EXPECT_EQ(std::find(keys.begin(), keys.end(), "wheel4.speed_rad_s"), keys.end());

  // A page opened late sees the session from its first cycle.
  const json h = http_get(s.port, "/api/history?keys=attitude.euler_x_deg,events").json();
  const json& euler = h["samples"]["attitude.euler_x_deg"];
  ASSERT_GE(euler.size(), 100u) << h.dump().substr(0, 300);
  EXPECT_DOUBLE_EQ(euler[0][0].get<double>(), 0.0);
  EXPECT_NEAR(euler[1][0].get<double>() - euler[0][0].get<double>(), 0.02, 1e-9);
  EXPECT_NEAR(euler[0][1].get<double>(), 68.1, 1.0);  // the file's initial attitude
  bool spun_up = false;
  for (const auto& e : h["samples"]["events"]) spun_up = spun_up || e[1].get<std::string>().find("spin_up") != std::string::npos;
  EXPECT_TRUE(spun_up);
  const json thin = http_get(s.port, "/api/history?keys=wheel1.speed_rad_s&start=1&end=2&max=10").json();
  const json& w = thin["samples"]["wheel1.speed_rad_s"];
  EXPECT_LE(w.size(), 10u);
  EXPECT_GE(w.size(), 5u);
  for (const auto& p : w) {
    EXPECT_GE(p[0].get<double>(), 1.0);
    EXPECT_LE(p[0].get<double>(), 2.0);
  }

  const auto refused = [&](const std::string& target, unsigned code, const std::string& why) {
    const HttpAnswer a = http_get(s.port, target);
    EXPECT_EQ(a.status, code) << target << ": " << a.body;
    EXPECT_NE(a.body.find(why), std::string::npos) << a.body;
  };
  refused("/api/history?keys=attitude.nope", 400, "unknown key");
  refused("/api/history?keys=attitude.rho&start=soon", 400, "not a number");
  refused("/api/history?keys=attitude.rho&max=0", 400, "whole number");
  refused("/api/history", 400, "keys=");
  refused("/api/launch", 404, "no endpoint");
  refused("/api/camera.jpg", 404, "no camera");
  EXPECT_EQ(http_request(s.port, http::verb::post, "/api/status", "{}").status, 405u);
  EXPECT_EQ(s.daemon->wait(60s), 0);
}

TEST(Console, AWebSocketClientGetsItsKeysAtTheConsoleRateAndTheEvents) {
  const ScratchDir dir("console-ws");
  LiveSession s(dir, kRwa, 10.0);
  ASSERT_NE(s.port, 0);
  s.wait_running(1.0);
  ConsoleWebSocket ws(s.port);
  ASSERT_TRUE(ws.connected()) << ws.error();
  ws.send({{"subscribe", {"attitude.euler_x_deg", "wheel1.speed_rad_s", "events"}}});
  ws.send({{"subscribe", {"attitude.euler_x_deg", "no.such_key"}}});
  const std::vector<json> first = ws.read_for(3000ms);
  const auto euler = samples_of(first, "attitude.euler_x_deg");
  const auto wheel = samples_of(first, "wheel1.speed_rad_s");
  // 20 Hz at most per key ([console] rate_hz default) of session time, from a 50 Hz loop.
  ASSERT_GE(euler.size(), 20u);
  const double span_s = euler.back()["t"].get<double>() - euler.front()["t"].get<double>();
  EXPECT_LE(static_cast<double>(euler.size() - 1), 20.0 * span_s + 1e-6);
  EXPECT_GE(static_cast<double>(euler.size() - 1), 15.0 * span_s);  // 16.7-20 Hz from 50 Hz rows
  EXPECT_EQ(wheel.size(), euler.size());
  for (std::size_t i = 1; i < euler.size(); ++i) {
    EXPECT_GT(euler[i]["t"].get<double>(), euler[i - 1]["t"].get<double>());
  }
  bool told_unknown = false;
  for (const auto& m : first) told_unknown = told_unknown || (m.is_object() && m.contains("error"));
  EXPECT_TRUE(told_unknown);
  for (const auto& m : first) {  // only what was asked for
    if (!m.is_array()) continue;
    for (const auto& sample : m) {
      const std::string key = sample["key"];
      EXPECT_TRUE(key == "attitude.euler_x_deg" || key == "wheel1.speed_rad_s" || key == "events") << key;
    }
  }

  ws.send({{"command", "mark looking at wheel 1"}, {"id", 7}});
  ws.send({{"unsubscribe", {"wheel1.speed_rad_s"}}});
  const std::vector<json> second = ws.read_for(1500ms);
  bool replied = false, marked = false;
  for (const auto& m : second) {
    if (m.is_object() && m.value("reply", 0) == 7) replied = m.value("ok", false);
  }
  for (const auto& e : samples_of(second, "events")) {
    marked = marked || e["value"].get<std::string>().find("mark looking at wheel 1") != std::string::npos;
  }
  EXPECT_TRUE(replied);
  EXPECT_TRUE(marked);
  const auto late = samples_of(second, "wheel1.speed_rad_s");
  const auto late_euler = samples_of(second, "attitude.euler_x_deg");
  ASSERT_FALSE(late_euler.empty());
  // At most the batch already on its way when the unsubscribe arrived.
  EXPECT_LE(late.size(), 2u);
  EXPECT_EQ(s.daemon->wait(60s), 0);
}

TEST(Console, AClientThatNeverReadsLosesItsOldestMessagesAndTheSessionRunsOn) {
  const ScratchDir dir("console-slow");
  // Every row to the client (1 kHz allowed, 50 Hz rows): the stalled queue fills in seconds.
  std::string toml = slurp(kRwa);
  toml += "\n[console]\nrate_hz = 1000\n";
  const fs::path config = write_session_file(dir.path(), "rwa_orthogonal3", toml);
  LiveSession s(dir, config.string(), 14.0);
  ASSERT_NE(s.port, 0);
  s.wait_running(0.5);
  std::vector<std::string> every;
  const json dictionary = http_get(s.port, "/api/dictionary").json();
  for (const auto& p : dictionary["points"]) every.push_back(p["key"]);
  ASSERT_GT(every.size(), 40u);
  ConsoleWebSocket stalled(s.port, 4096);
  ConsoleWebSocket reader(s.port);
  ASSERT_TRUE(stalled.connected() && reader.connected());
  stalled.send({{"subscribe", every}});
  reader.send({{"subscribe", {"attitude.euler_x_deg"}}});
  // The reader keeps its stream while the other client's backlog overflows.
  const std::vector<json> read = reader.read_for(9000ms);
  const auto euler = samples_of(read, "attitude.euler_x_deg");
  EXPECT_GE(euler.size(), 200u);  // 50 Hz rows over 9 s: 450 when the machine keeps up
  const json status = http_get(s.port, "/api/status").json();
  EXPECT_GT(status["console"]["dropped_messages"].get<int>(), 0) << status["console"].dump();
  EXPECT_EQ(status["console"]["clients"], 2);
  // When it reads again, the stalled client is told how much it lost.
  bool told = false;
  for (int i = 0; i < 2000 && !told; ++i) {
    const auto m = stalled.read(2000ms);
    if (!m) break;
    told = m->is_object() && m->contains("dropped") && (*m)["dropped"].get<int>() > 0;
  }
  EXPECT_TRUE(told);
  EXPECT_EQ(s.daemon->wait(60s), 0);
  const json summary = read_summary(s.run_dir);
  EXPECT_EQ(summary["recorder"]["dropped"], 0);
  EXPECT_NEAR(summary["duration_s"].get<double>(), 14.0, 0.05);
}

// Resident memory of a process [KiB] (VmRSS), 0 when it cannot be read.
long resident_kib(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.starts_with("VmRSS:")) return std::stol(line.substr(6));
  }
  return 0;
}

// The load of docs/performance.md "Console load" as a check of what it must not cost: every row
// recorded, every reading client served, the daemon's memory flat. (Its timing is measured by
// bench/console_load.py, never judged here.)
TEST(Console, TwentyReadingClientsAndAStalledOneLoseTheSessionNothing) {
  const ScratchDir dir("console-load");
  LiveSession s(dir, kRwa, 12.0);
  ASSERT_NE(s.port, 0);
  s.wait_running(0.5);
  const json dictionary = http_get(s.port, "/api/dictionary").json();
  std::vector<std::string> every;
  for (const auto& p : dictionary["points"]) every.push_back(p["key"]);
  std::vector<std::unique_ptr<ConsoleWebSocket>> readers;
  for (int i = 0; i < 20; ++i) {
    readers.push_back(std::make_unique<ConsoleWebSocket>(s.port));
    ASSERT_TRUE(readers.back()->connected()) << readers.back()->error();
    readers.back()->send({{"subscribe", every}});
  }
  ConsoleWebSocket stalled(s.port, 4096);
  stalled.send({{"subscribe", every}});
  std::this_thread::sleep_for(1000ms);
  const long rss_start = resident_kib(s.daemon->pid());
  std::vector<std::vector<double>> times(readers.size());  // of each reader's samples
  const auto end = std::chrono::steady_clock::now() + 7s;
  while (std::chrono::steady_clock::now() < end) {
    for (std::size_t i = 0; i < readers.size(); ++i) {
      for (const auto& m : readers[i]->read_for(20ms)) {
        for (const auto& sample : samples_of({m}, "attitude.euler_x_deg")) times[i].push_back(sample["t"]);
      }
    }
  }
  const long rss_end = resident_kib(s.daemon->pid());
  for (std::size_t i = 0; i < readers.size(); ++i) {
    ASSERT_GE(times[i].size(), 40u) << "reader " << i;  // 20 Hz over 8 s of session: 160
    // At most console.rate_hz (20) per second of session time, however late they were read.
    const double span_s = times[i].back() - times[i].front();
    EXPECT_LE(static_cast<double>(times[i].size() - 1), 20.0 * span_s + 1e-6) << "reader " << i;
  }
#if !defined(__SANITIZE_ADDRESS__)  // ASan keeps up to 256 MB of freed memory in quarantine
  EXPECT_LT(rss_end - rss_start, 20 * 1024) << rss_start << " -> " << rss_end << " KiB";
#else
  (void)rss_start;
  (void)rss_end;
#endif
  EXPECT_EQ(http_get(s.port, "/api/status").json()["console"]["clients"], 21);
  EXPECT_EQ(s.daemon->wait(60s), 0);
  const json summary = read_summary(s.run_dir);
  EXPECT_EQ(summary["recorder"]["dropped"], 0);
  EXPECT_NEAR(summary["duration_s"].get<double>(), 12.0, 0.05);
}

TEST(Console, CommandsAreAnsweredOkOrWithTheReasonAndCtlExitsByTheAnswer) {
  const ScratchDir dir("console-commands");
  LiveSession s(dir, kRwa, 40.0);
  ASSERT_NE(s.port, 0);
  s.wait_running(1.0);
  const auto ok = [&](const std::string& words) {
    int rc = -1;
    const std::string out = s.ctl(words, &rc);
    EXPECT_EQ(rc, 0) << words << ": " << out;
    return out;
  };
  const auto refused = [&](const std::string& words, const std::string& why) {
    int rc = -1;
    const std::string out = s.ctl(words, &rc);
    EXPECT_EQ(rc, 1) << words << ": " << out;
    EXPECT_NE(out.find(why), std::string::npos) << words << ": " << out;
  };
  EXPECT_NE(ok("status").find("\"state\": \"running\""), std::string::npos);
  ok("fault wheel1:bias=0.1");
  refused("fault wheel1:short", "cannot be applied by the daemon");
  refused("fault wheel9:fail", "1..4");
  refused("clear wheel2", "no fault is active on wheel2");
  const json active = http_get(s.port, "/api/status").json()["faults_active"];
  ASSERT_EQ(active.size(), 1u);
  EXPECT_TRUE(active[0].get<std::string>().starts_with("wheel1:bias=0.1@"));
  ok("clear wheel1");
  ok("target euler 5 0 0");
  refused("target quat 1 1 0 0", "not a unit quaternion");
  refused("target 0.1 0.2", "target euler X Y Z");
  ok("mark 'looking at the slew'");
  refused("launch", "unknown command");
  const HttpAnswer not_json = http_request(s.port, http::verb::post, "/api/command", "fault wheel1:fail");
  EXPECT_EQ(not_json.status, 400u);
  EXPECT_NE(not_json.body.find("{\\\"command\\\": \\\"TEXT\\\"}"), std::string::npos) << not_json.body;
  std::this_thread::sleep_for(500ms);
  ok("stop");
  EXPECT_EQ(s.daemon->wait(30s), 0);  // the operator's stop is a normal end
  int rc = -1;
  run_shell(std::string(HILSTATION_BINARY) + " ctl --url http://127.0.0.1:" + std::to_string(s.port) +
                " status 2>&1", &rc);
  EXPECT_EQ(rc, 2);  // nobody there any more

  const json summary = read_summary(s.run_dir);
  EXPECT_EQ(summary["safe_stop"]["reason"], "operator");
  EXPECT_EQ(summary["safe_stop"]["acknowledged"], true);
  EXPECT_LT(summary["duration_s"].get<double>(), 39.0);
  std::vector<std::string> commands;
  for (const auto& c : summary["commands"]) {
    commands.push_back(c["command"]);
    EXPECT_TRUE(c["source"].get<std::string>().starts_with("http 127.0.0.1:"));
  }
  ASSERT_EQ(commands.size(), 5u) << summary["commands"].dump();
  EXPECT_TRUE(commands[0].starts_with("fault wheel1:bias=0.1@"));
  EXPECT_EQ(std::vector<std::string>(commands.begin() + 1, commands.end()),
            (std::vector<std::string>{"clear wheel1", "target euler 5 0 0",
                                      "mark looking at the slew", "stop"}));
  const std::string events = slurp(s.run_dir / "events.log");
  EXPECT_NE(events.find("command: http 127.0.0.1:"), std::string::npos);
  EXPECT_TRUE(std::regex_search(events, std::regex(R"(fault 0 \(wheel1:bias=0\.1@[0-9.]+\) activated)")));
  EXPECT_NE(events.find("reason operator, 0 V acknowledged"), std::string::npos);
}

TEST(Console, OffLoopbackEveryRequestCarriesTheToken) {
  const ScratchDir dir("console-token");
  int rc = -1;
  const std::string refused = run_shell(std::string(HILSTATION_BINARY) + " run " + kRwa +
                                            " --emulate --listen 0.0.0.0:0 --duration 2 --out " +
                                            (dir.path() / "refused").string() + " 2>&1",
                                        &rc);
  EXPECT_NE(rc, 0);
  EXPECT_NE(refused.find("needs --token-file"), std::string::npos) << refused;
  EXPECT_FALSE(fs::exists(dir.path() / "refused" / "summary.json"));

  std::ofstream(dir.path() / "token") << "s3cret-token\n";
  LiveSession s(dir, kRwa, 30.0,
                {"--listen", "0.0.0.0:0", "--token-file", (dir.path() / "token").string()});
  ASSERT_NE(s.port, 0);
  EXPECT_EQ(http_get(s.port, "/api/status").status, 401u);
  EXPECT_EQ(http_get(s.port, "/api/status", {{"Authorization", "Bearer wrong-token!"}}).status, 401u);
  EXPECT_EQ(http_get(s.port, "/api/status?token=s3cret-token").status, 200u);
  EXPECT_EQ(http_get(s.port, "/api/dictionary", {{"Authorization", "Bearer s3cret-token"}}).status, 200u);
  EXPECT_EQ(http_get(s.port, "/api/status", {{"Cookie", "hilstation_token=s3cret-token"}}).status, 200u);
  EXPECT_EQ(post_command(s.port, "stop").status, 401u);  // and nothing happens
  ConsoleWebSocket anonymous(s.port);
  EXPECT_FALSE(anonymous.connected());
  ConsoleWebSocket with_token(s.port, 0, "/ws?token=s3cret-token");
  EXPECT_TRUE(with_token.connected()) << with_token.error();
  const json running = s.wait_running(0.5, "?token=s3cret-token");  // the stop did nothing
  EXPECT_TRUE(running["commands"].empty());
  const HttpAnswer stop = http_request(s.port, http::verb::post, "/api/command",
                                       json{{"command", "stop"}}.dump(),
                                       {{"Authorization", "Bearer s3cret-token"}});
  EXPECT_EQ(stop.status, 200u) << stop.body;
  EXPECT_EQ(s.daemon->wait(30s), 0);
  EXPECT_EQ(read_summary(s.run_dir)["safe_stop"]["reason"], "operator");
}

TEST(Console, RefusesOversizedRequestsAndPathsOutOfTheWebRoot) {
  const ScratchDir dir("console-limits");
  fs::create_directories(dir.path() / "web");
  std::ofstream(dir.path() / "web" / "index.html") << "<!doctype html><title>console</title>";
  std::ofstream(dir.path() / "secret.txt") << "not for the web";
  LiveSession s(dir, kRwa, 4.0, {"--web-root", (dir.path() / "web").string()});
  ASSERT_NE(s.port, 0);
  const HttpAnswer big = http_request(s.port, http::verb::post, "/api/command",
                                      json{{"command", "mark " + std::string(100'000, 'x')}}.dump());
  EXPECT_EQ(big.status, 413u) << big.body;
  const HttpAnswer page = http_get(s.port, "/");
  EXPECT_EQ(page.status, 200u);
  EXPECT_EQ(page.content_type, "text/html; charset=utf-8");
  EXPECT_NE(page.body.find("<title>console</title>"), std::string::npos);
  for (const char* path : {"/../secret.txt", "/%2e%2e/secret.txt", "/web/../../secret.txt"}) {
    const HttpAnswer a = http_get(s.port, path);
    EXPECT_NE(a.status, 200u) << path;
    EXPECT_EQ(a.body.find("not for the web"), std::string::npos) << path;
  }
  EXPECT_EQ(http_get(s.port, "/missing.js").status, 404u);
  EXPECT_EQ(s.daemon->wait(60s), 0);
}

TEST(Console, APortAlreadyTakenIsSaidAndTheSessionRunsWithoutIt) {
  const ScratchDir dir("console-taken");
  console_net::asio::io_context io;
  console_net::tcp::acceptor taken(io, {console_net::asio::ip::make_address("127.0.0.1"), 0});
  const unsigned short port = taken.local_endpoint().port();
  DaemonProcess daemon({"run", kRwa, "--emulate", "--quiet", "--duration", "3", "--out",
                        (dir.path() / "run").string(), "--listen",
                        "127.0.0.1:" + std::to_string(port)},
                       dir.path() / "stderr.txt");
  EXPECT_EQ(daemon.wait(60s), 0);
  const std::string err = slurp(dir.path() / "stderr.txt");
  EXPECT_NE(err.find("console: not started (127.0.0.1:" + std::to_string(port)), std::string::npos) << err;
  EXPECT_NE(err.find("the session runs without it"), std::string::npos) << err;
  EXPECT_EQ(read_summary(dir.path() / "run")["safe_stop"]["reason"], "completed");
}

TEST(Console, PlotJugglerGetsOneFlatJsonObjectPerCycle) {
  const ScratchDir dir("console-udp");
  console_net::asio::io_context io;
  console_net::asio::ip::udp::socket socket(io, {console_net::asio::ip::make_address("127.0.0.1"), 0});
  socket.set_option(console_net::asio::socket_base::receive_buffer_size(4 << 20));
  const unsigned short port = socket.local_endpoint().port();
  DaemonProcess daemon({"run", kRwa, "--emulate", "--quiet", "--duration", "3", "--out",
                        (dir.path() / "run").string(), "--no-listen", "--udp",
                        "127.0.0.1:" + std::to_string(port)},
                       dir.path() / "stderr.txt");
  EXPECT_EQ(daemon.wait(60s), 0);
  const std::string err = slurp(dir.path() / "stderr.txt");
  EXPECT_EQ(err.find("console: http"), std::string::npos) << err;  // --no-listen
  socket.non_blocking(true);
  std::vector<json> datagrams;
  std::array<char, 65536> buffer{};
  console_net::beast::error_code ec;
  while (true) {
    const std::size_t n = socket.receive(console_net::asio::buffer(buffer), 0, ec);
    if (ec) break;
    datagrams.push_back(json::parse(std::string(buffer.data(), n), nullptr, false));
  }
  ASSERT_GE(datagrams.size(), 140u);  // 3 s at 50 Hz: 150 rows
  EXPECT_LE(datagrams.size(), 151u);
  for (std::size_t i = 0; i < datagrams.size(); ++i) {
    const json& d = datagrams[i];
    ASSERT_TRUE(d.is_object());
    EXPECT_TRUE(d.contains("attitude.euler_x_deg") && d.contains("wheel3.voltage_V")) << d.dump();
    if (i > 0) {
      EXPECT_NEAR(d["t"].get<double>() - datagrams[i - 1]["t"].get<double>(), 0.02, 1e-6);
    }
  }
}

TEST(Console, ASafeSessionTakesATableTargetAndStopsWithItsValvesClosed) {
  const ScratchDir dir("console-safe");
  LiveSession s(dir, HILSTATION_SOURCE_DIR "/config/safe_full.toml", 40.0);
  ASSERT_NE(s.port, 0);
  const json status = s.wait_running(1.0);
  EXPECT_EQ(status["kind"], "safe");
  EXPECT_EQ(status["table_m"], json({3.0, 2.0}));
  EXPECT_TRUE(status.value("camera_url", "").starts_with("http://127.0.0.1:")) << status.dump();
  const json dict = http_get(s.port, "/api/dictionary").json();
  EXPECT_EQ(dict["kind"], "safe");
  // The daemon's own copy of the camera: the first request starts the snapshots.
  HttpAnswer camera;
  for (int i = 0; i < 50 && camera.status != 200; ++i) {
    camera = http_get(s.port, "/api/camera.jpg");
    if (camera.status != 200) std::this_thread::sleep_for(100ms);
  }
  EXPECT_EQ(camera.status, 200u) << camera.body;
  EXPECT_EQ(camera.content_type, "image/jpeg");
  ASSERT_GE(camera.body.size(), 1000u);
  EXPECT_EQ(static_cast<unsigned char>(camera.body[0]), 0xFF);
  EXPECT_EQ(static_cast<unsigned char>(camera.body[1]), 0xD8);
  int rc = -1;
  EXPECT_NE(s.ctl("target 1.4 0", &rc).find("not on the table"), std::string::npos);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(s.ctl("target euler 1 2 3", &rc).find("target X Y"), std::string::npos);
  EXPECT_EQ(rc, 1);
  s.ctl("target 0.3 -0.2", &rc);
  EXPECT_EQ(rc, 0);
  std::this_thread::sleep_for(1000ms);
  const json h = http_get(s.port, "/api/history?keys=safe.target_x_m,safe.target_y_m&start=" +
                                      std::to_string(http_get(s.port, "/api/status").json()["t_s"].get<double>() - 0.3))
                     .json();
  ASSERT_FALSE(h["samples"]["safe.target_x_m"].empty()) << h.dump();
  EXPECT_DOUBLE_EQ(h["samples"]["safe.target_x_m"].back()[1].get<double>(), 0.3);
  EXPECT_DOUBLE_EQ(h["samples"]["safe.target_y_m"].back()[1].get<double>(), -0.2);
  s.ctl("stop", &rc);
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(s.daemon->wait(30s), 0);
  const json summary = read_summary(s.run_dir);
  EXPECT_EQ(summary["safe_stop"]["reason"], "operator");
  EXPECT_EQ(summary["safe_stop"]["acknowledged"], true);
}

}  // namespace
}  // namespace hilstation::test
