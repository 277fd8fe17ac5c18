// sss-soak: a soak test of sssd (docs/soak.md). Starts its own sssd, runs N WebSocket
// sessions for M minutes with random parameter changes, resizes, quality changes, pings, HTTP
// renders and reconnects, samples the server's RSS (/proc/PID/status) and open file
// descriptors (/proc/PID/fd) as it goes, and fails when
//   - sssd exits (crash),
//   - RSS grows more than --rss-growth (5 %) after the warm-up, both in the median of the
//     samples of the second half of the rest of the run against that of its first half and in
//     the second half's peak against the first half's,
//   - the idle server holds more descriptors at the end than at the start,
//   - any session sees an error or a transport failure, or gets no frames.
//
//   sss-soak [--minutes 30] [--sessions 8] [--warmup 60] [--sample 5] [--rss-growth 0.05] [--seed N]
//            [--json FILE]
//            [-- extra sssd options]
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "clients.h"
#include "command_line.h"
#include "rss_growth.h"
#include "sssd_process.h"

using namespace sss::test;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
  double minutes = 30;
  int sessions = 8;
  double warmupSeconds = 60;
  double sampleSeconds = 5;
  double rssGrowth = 0.05;
  unsigned seed = 1;
  std::string jsonPath;
  std::vector<std::string> sssdArgs;
};

struct Sample {
  double t;
  long rssKiB;
  int fds;
  uint64_t frames;
};

struct Totals {
  std::atomic<uint64_t> frames{0}, updates{0}, resizes{0}, reconnects{0}, pings{0},
      httpRenders{0}, serverErrors{0}, transportErrors{0};
  std::mutex mutex;
  std::vector<std::string> firstErrors;
  void error(std::atomic<uint64_t>& counter, const std::string& what) {
    ++counter;
    std::lock_guard lock(mutex);
    if (firstErrors.size() < 10) firstErrors.push_back(what);
  }
};

const std::pair<int, int> kSizes[] = {{160, 90}, {320, 180}, {480, 270}, {640, 360}};
const char* kViews[] = {"final", "diffuse", "specular", "depth", "matte", "bloom"};
const char* kModes[] = {"separable", "six_gaussian"};

void runSession(int index, unsigned short port, Clock::time_point end, unsigned seed,
                Totals& totals) {
  std::mt19937 rng(seed * 7919u + static_cast<unsigned>(index));
  auto pick = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); };
  auto real = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  while (Clock::now() < end) {
    WsClient c(port);
    if (!c.connect() || !c.readType("hello", std::chrono::seconds(30))) {
      std::string why = c.error();
      if (const auto& refusal = c.rejected())
        why += " (" + std::to_string(refusal->result_int()) + ": " + refusal->body() + ")";
      totals.error(totals.transportErrors, "session " + std::to_string(index) + ": " + why);
      std::this_thread::sleep_for(std::chrono::seconds(1));
      continue;
    }
    uint32_t seq = 0;
    const int actions = 10 + pick(40);  // then reconnect
    for (int i = 0; i < actions && Clock::now() < end; ++i) {
      json m;
      const int what = pick(10);
      ++seq;
      if (what < 5) {
        json patch = {{"camera", {{"yaw", real(-180, 180)}, {"pitch", real(-30, 30)},
                                  {"distance", real(0.35, 0.9)}}}};
        if (pick(4) == 0) patch["debug"] = {{"view", kViews[pick(6)]}};
        if (pick(8) == 0) patch["sss"] = {{"mode", kModes[pick(2)]}};
        m = {{"type", "params"}, {"seq", seq}, {"params", patch}};
        ++totals.updates;
      } else if (what < 8) {
        const auto [w, h] = kSizes[pick(4)];
        m = {{"type", "resize"}, {"seq", seq}, {"width", w}, {"height", h}};
        ++totals.resizes;
      } else if (what < 9) {
        m = {{"type", "quality"}, {"seq", seq}, {"jpeg", 30 + pick(70)}};
      } else {
        m = {{"type", "ping"}, {"seq", seq}};
      }
      if (!c.sendJson(m)) {
        totals.error(totals.transportErrors, "send: " + c.error());
        break;
      }
      if (m["type"] == "ping") {
        ++totals.pings;
        if (!c.readType("pong", std::chrono::seconds(60)))
          totals.error(totals.transportErrors, "no pong: " + c.error());
        continue;
      }
      // Read up to the frame that shows this message (or the server's "unchanged" answer);
      // an error reply is a failure.
      bool done = false;
      while (!done) {
        auto msg = c.read(std::chrono::seconds(60));
        if (!msg) {
          totals.error(totals.transportErrors, "read: " + c.error());
          break;
        }
        if (!msg->binary) {
          auto j = json::parse(msg->data, nullptr, false);
          if (j.value("type", "") == "error")
            totals.error(totals.serverErrors, "server error: " + msg->data);
          // A message that changed nothing (a resize to the current size) gets no frame.
          if (j.value("type", "") == "unchanged" && j.value("seq", 0u) >= seq) done = true;
          continue;
        }
        ++totals.frames;
        std::span<const uint8_t> bytes(reinterpret_cast<const uint8_t*>(msg->data.data()),
                                       msg->data.size());
        auto h = sss::server::decodeFrameHeader(bytes);
        done = h && h->seq >= seq;
      }
      if (!done) break;
      if (index == 0 && pick(15) == 0) {  // now and then a one-shot render beside the streams
        auto r = postRender(port, {{"width", 320}, {"height", 180}, {"format", pick(2) ? "png" : "jpeg"}});
        if (r.status() == 200)
          ++totals.httpRenders;
        else if (r.status() != 503)
          totals.error(totals.serverErrors, "HTTP render: " + std::to_string(r.status()) + " " + r.error);
      }
    }
    c.close();
    ++totals.reconnects;
  }
}

// The command line into `o`: an exit code when the soak is not to run (0 after --help, 2 for
// bad options).
std::optional<int> parseOptions(int argc, char** argv, Options& o) {
  sss::cli::CommandLine cli("sss-soak", "sss-soak: sessions against its own sssd for minutes, watching its RSS and "
                                        "file descriptors (docs/soak.md)");
  cli.number("--minutes", o.minutes, 0.01, 10080.0, "how long the sessions run");
  cli.number("--sessions", o.sessions, 1, 256, "sessions at once");
  cli.number("--warmup", o.warmupSeconds, 0.0, 3600.0, "seconds before RSS growth counts");
  cli.number("--sample", o.sampleSeconds, 0.1, 600.0, "seconds between samples of RSS and descriptors");
  cli.number("--rss-growth", o.rssGrowth, 0.001, 1.0, "the RSS growth that fails the soak, a fraction");
  cli.number("--seed", o.seed, 0u, ~0u, "seed of the sessions' random changes");
  cli.text("--json", o.jsonPath, "FILE", "write the samples and totals there as JSON");
  cli.passThrough(o.sssdArgs, "options for sssd, after the soak's own");
  return cli.parseOrExit(argc, argv);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (auto exitCode = parseOptions(argc, argv, o)) return *exitCode;
  // Room for twice the sessions: a session's slot is freed when its last frame has rendered,
  // which on a 2-core CPU device with eight sessions' frames queued can be half a second after
  // its client left, and every client here reconnects at once (a real one waits out the 503's
  // Retry-After). Sessions that never free their slot are caught at the end instead: the
  // count must come back to zero.
  std::vector<std::string> args = {"--log-level", "warn", "--max-sessions",
                                   std::to_string(o.sessions * 2)};
  args.insert(args.end(), o.sssdArgs.begin(), o.sssdArgs.end());
  SssdProcess server(args);
  if (!server.ok()) {
    std::cerr << "sss-soak: sssd did not start: " << server.error() << "\n";
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const int idleFdsBefore = server.fdCount();
  const long rssStart = server.rssKiB();

  Totals totals;
  const auto start = Clock::now();
  const auto end = start + std::chrono::milliseconds(static_cast<int64_t>(o.minutes * 60000));
  std::vector<std::thread> threads;
  for (int i = 0; i < o.sessions; ++i)
    threads.emplace_back(runSession, i, server.port(), end, o.seed, std::ref(totals));

  std::vector<Sample> samples;
  bool crashed = false;
  while (Clock::now() < end) {
    std::this_thread::sleep_until(
        std::min(end, Clock::now() + std::chrono::milliseconds(
                                          static_cast<int64_t>(o.sampleSeconds * 1000))));
    if (server.waitExit(std::chrono::milliseconds(0)) || !server.error().empty()) {
      crashed = true;
      break;
    }
    const double t = std::chrono::duration<double>(Clock::now() - start).count();
    samples.push_back({t, server.rssKiB(), server.fdCount(), totals.frames.load()});
    std::fprintf(stderr, "sss-soak: t=%6.0f s  rss=%7ld KiB  fds=%3d  frames=%llu\n", t,
                 samples.back().rssKiB, samples.back().fds,
                 static_cast<unsigned long long>(samples.back().frames));
  }
  for (auto& t : threads) t.join();

  // Idle again: every session closed on the server side too.
  int idleFdsAfter = -1;
  int sessionsAfter = -1;
  if (!crashed) {
    const auto deadline = Clock::now() + std::chrono::seconds(20);
    while (Clock::now() < deadline) {
      auto h = httpGet(server.port(), "/healthz");
      if (h.ok) sessionsAfter = h.json().value("sessions", -1);
      if (sessionsAfter == 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));  // polling: the session count
    }
    std::this_thread::sleep_for(std::chrono::seconds(3));  // lingering HTTP closes end (2 s)
    idleFdsAfter = server.fdCount();
    crashed = server.waitExit(std::chrono::milliseconds(0)).has_value();
  }

  // RSS: the first half after the warm-up against the second half, in the median and in the
  // peak; it fails when both grew past the bound (rss_growth.h). RSS swings by tens of MiB with
  // the mix of frame sizes the sessions happen to hold (each has one render target) and with
  // what the allocator has not yet given back. A leak grows with the work done: it lifts the
  // whole second half, so its median, and its top, so its peak. Either alone misled:
  // - the peak alone: in 2-minute CI runs with the validation layer, stretches of a few
  //   samples where several sessions held the largest sizes at once lifted it (+6.1 %, two
  //   samples; then the 90th percentile +7.9 %, four samples of 23, 2026-12-21), each gone by
  //   the next samples, the medians within 1 %;
  // - the median alone: with interactive frames at half size (2026-12-22) the heap's
  //   high-water mark was still filling at the end of the 30 s warm-up, so the first half's
  //   median sat below the second's (+8.8 %, 454 -> 494 MiB) while the peaks of every minute
  //   were the same 494 MiB: a heap that has reached its high-water mark, not a leak.
  long rssPeak = 0;
  std::vector<RssSample> rss;
  for (const auto& s : samples) {
    rssPeak = std::max(rssPeak, s.rssKiB);
    rss.push_back({s.t, s.rssKiB});
  }
  const double runSeconds = samples.empty() ? 0 : samples.back().t;
  const RssGrowth growth = rssGrowth(rss, o.warmupSeconds);

  std::vector<std::string> failures;
  if (crashed) failures.push_back("sssd exited during the soak: " + server.error());
  if (!growth.comparable)
    failures.push_back("the run is too short to compare RSS after the warm-up");
  else if (growth.grew(o.rssGrowth))
    failures.push_back("RSS grew after the warm-up: the median " + std::to_string(growth.median * 100) + " % (" +
                       std::to_string(growth.medianFirst) + " -> " + std::to_string(growth.medianSecond) +
                       " KiB), the peak " + std::to_string(growth.peak * 100) + " % (" +
                       std::to_string(growth.peakFirst) + " -> " + std::to_string(growth.peakSecond) + " KiB)");
  if (!crashed && sessionsAfter != 0)
    failures.push_back(std::to_string(sessionsAfter) + " sessions still open 20 s after every client left");
  if (idleFdsAfter > idleFdsBefore)
    failures.push_back("open descriptors grew from " + std::to_string(idleFdsBefore) + " to " +
                       std::to_string(idleFdsAfter) + " (idle before / after)");
  if (totals.serverErrors || totals.transportErrors)
    failures.push_back(std::to_string(totals.serverErrors.load()) + " server errors, " +
                       std::to_string(totals.transportErrors.load()) + " transport errors");
  if (totals.frames == 0) failures.push_back("no frames");

  json report = {
      {"minutes", o.minutes},
      {"sessions", o.sessions},
      {"frames", totals.frames.load()},
      {"fps", runSeconds > 0 ? double(totals.frames.load()) / runSeconds : 0.0},
      {"updates", totals.updates.load()},
      {"resizes", totals.resizes.load()},
      {"pings", totals.pings.load()},
      {"reconnects", totals.reconnects.load()},
      {"http_renders", totals.httpRenders.load()},
      {"server_errors", totals.serverErrors.load()},
      {"transport_errors", totals.transportErrors.load()},
      {"rss_kib", {{"start", rssStart}, {"after_warmup", growth.medianFirst}, {"end", growth.medianSecond},
                   {"peak", rssPeak}, {"growth", growth.median}, {"peak_first_half", growth.peakFirst},
                   {"peak_second_half", growth.peakSecond}, {"peak_growth", growth.peak}}},
      {"fds", {{"idle_before", idleFdsBefore}, {"idle_after", idleFdsAfter}}},
      {"sessions_after", sessionsAfter},
      {"errors", totals.firstErrors},
      {"failures", failures},
      {"ok", failures.empty()},
  };
  json series = json::array();
  for (const auto& s : samples) series.push_back({s.t, s.rssKiB, s.fds, s.frames});
  report["samples"] = series;
  if (!o.jsonPath.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(std::filesystem::path(o.jsonPath).parent_path(), ec);
    std::ofstream(o.jsonPath) << report.dump(1) << "\n";
  }
  json brief = report;
  brief.erase("samples");
  std::cout << brief.dump() << "\n";
  // The figures docs/soak.md records: RSS peak per minute of the run.
  // (The last sample, a moment past the end, counts in the last minute.)
  const int lastMinute = std::max(0, int(std::ceil(o.minutes)) - 1);
  auto minuteOf = [&](const Sample& s) { return std::min(int(s.t / 60), lastMinute); };
  std::string perMinute;
  for (size_t i = 0; i < samples.size();) {
    const int minute = minuteOf(samples[i]);
    long peak = 0;
    for (; i < samples.size() && minuteOf(samples[i]) == minute; ++i) peak = std::max(peak, samples[i].rssKiB);
    perMinute += (perMinute.empty() ? "" : ", ") + std::to_string((peak + 512) / 1024);
  }
  std::cerr << "sss-soak: RSS peak per minute (MiB): " << perMinute << "; growth after the warm-up: median "
            << growth.median * 100 << " %, peak " << growth.peak * 100 << " % (fails when both exceed " << o.rssGrowth * 100
            << " %)\n";
  for (const auto& f : failures) std::cerr << "sss-soak: FAIL: " << f << "\n";
  return failures.empty() ? 0 : 1;
}
