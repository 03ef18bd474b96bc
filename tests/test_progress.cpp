// Progress output: plain lines when logging, a rewritten live line on a terminal, nothing when
// quiet; the hook is safe to call from several threads.
#include <catch2/catch.hpp>

#include <sstream>
#include <regex>
#include <thread>
#include <vector>

#include "hulk/common/progress.hpp"

using namespace hulk;

TEST_CASE("log mode: one plain line per finished phase and per line()") {
  std::ostringstream out;
  {
    Progress p(ProgressMode::Log, out);
    p.begin("reading", 4);
    p.hook()("solids", 2, 4);
    p.end("4 solids");
    p.line("cycle 0: 8 cells");
  }
  const std::string s = out.str();
  CHECK(s.find('\r') == std::string::npos);
  CHECK(std::regex_match(s, std::regex("reading: 4 solids \\([0-9.]+ s\\)\ncycle 0: 8 cells\n")));
}

TEST_CASE("quiet mode prints nothing") {
  std::ostringstream out;
  {
    Progress p(ProgressMode::Quiet, out);
    p.begin("reading", 4);
    p.hook()("solids", 2, 4);
    p.line("cycle 0");
    p.end("done");
  }
  CHECK(out.str().empty());
}

TEST_CASE("terminal mode redraws the live line with fraction and elapsed time, from many threads") {
  std::ostringstream out;
  {
    Progress p(ProgressMode::Terminal, out, 0.005);
    p.begin("building", 1000);
    auto hook = p.hook();
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
      threads.emplace_back([&, t] {
        for (int i = 0; i < 250; ++i) hook("trees", static_cast<std::size_t>(t * 250 + i + 1), 1000);
      });
    for (auto& t : threads) t.join();
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    p.line("cycle 0: 8 cells");
    p.end("1000 trees");
  }
  const std::string s = out.str();
  CHECK(s.find("\r\033[Kbuilding 0/1000 (0%), 0.0 s") != std::string::npos);
  CHECK(std::regex_search(s, std::regex("\r\033\\[Kbuilding: trees [0-9]+/1000 \\([0-9]+%\\), [0-9.]+ s")));
  CHECK(std::regex_search(s, std::regex("\r\033\\[Kcycle 0: 8 cells\n")));
  // The finished phase is a permanent line after the live line was cleared; nothing after it.
  CHECK(std::regex_search(s, std::regex("\r\033\\[Kbuilding: 1000 trees \\([0-9.]+ s\\)\n$")));
}

TEST_CASE("progress_text") {
  CHECK(progress_text("cycles", 1, 4, 2.26) == "cycles 1/4 (25%), 2.3 s");
  CHECK(progress_text("writing a.vtu", 0, 0, 0.04) == "writing a.vtu, 0.0 s");
}
