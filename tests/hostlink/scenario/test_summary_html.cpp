// The battery page (summary_html) from a real battery of stand-in executables
// (tests/harness/fake-bin): one row per scenario, every link resolves to a file that exists (the
// page written in another folder than the runs), the sort and filter script and the replay commands
// are there, no resource is fetched from outside the page.
#include <gtest/gtest.h>

#include <cstdlib>
#include <regex>
#include <set>
#include <vector>

#include "test_util.hpp"
#include "vigil/scenario/runner.hpp"
#include "vigil/test/source_dir.hpp"

namespace vs = vigil::scenario;
using vs::testing::slurp;
using vs::testing::TempDir;

namespace {

const std::filesystem::path kFakeBin = vigil::test::source_dir() / "tests/harness/fake-bin";

/// Percent-decoding of an href path (the page encodes spaces and the like).
std::string url_decode(const std::string& s) {
  std::string o;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size()) {
      o += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      o += s[i];
    }
  }
  return o;
}

std::string unescape(std::string s) {
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"&amp;", "&"},
                                 {"&lt;", "<"},
                                 {"&gt;", ">"},
                                 {"&quot;", "\""},
                                 {"&#39;", "'"}}) {
    for (std::size_t p = 0; (p = s.find(from, p)) != std::string::npos;)
      s.replace(p, from.size(), to), p += to.size();
  }
  return s;
}

}  // namespace

TEST(SummaryHtml, EveryScenarioIsARowAndEveryLinkResolves) {
  TempDir d;
  d.write("p.prog", "COLLIDE\n");
  // Two links x two speeds, and a folder name that needs escaping in a URL.
  auto loaded = vs::load_scenario_file(
      d.write("s.yaml",
              "program: p.prog\nduration_s: 0.5\nlinks: [clean, delay50]\nspeeds: {half: 50, full: "
              "100}\nexpect: {danger: true}\n"));
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  ASSERT_EQ(loaded->size(), 4u);
  vs::RunnerOptions o;
  o.bin_dir = kFakeBin;
  o.out_dir = d.path() / "run folder" / "out";
  o.domain_base = 7;
  o.slack_s = 10.0;
  o.watchdog_grace_s = 1.0;
  const auto results = vs::run_battery(*loaded, o, vs::BatteryOptions{});
  ASSERT_EQ(results.size(), 4u);
  const auto summary = vs::summary_json(results, 2.5, "vigil-scenario battery <test>");

  // The page in a sibling folder: every link must climb out of it.
  const auto page_file = d.path() / "pages" / "battery.html";
  std::filesystem::create_directories(page_file.parent_path());
  const std::string page = vs::summary_html(summary, page_file);
  std::ofstream(page_file) << page;

  EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(page.find("vigil-scenario battery &lt;test&gt;"), std::string::npos)
      << "the command, escaped";
  // One row per scenario, by name.
  std::set<std::string> names;
  const std::regex row(
      R"re(<tr class="(PASS|FAIL|ERROR)" data-verdict="[A-Z]+" data-name="([^"]+)")re");
  for (auto it = std::sregex_iterator(page.begin(), page.end(), row); it != std::sregex_iterator();
       ++it) {
    names.insert(unescape((*it)[2]));
  }
  ASSERT_EQ(names.size(), results.size());
  for (const auto& r : results) EXPECT_TRUE(names.count(r.scenario.name)) << r.scenario.name;

  // Every href but the replay links is relative and names an existing file or folder; each row
  // has its plots.
  const std::regex link(R"re(<a href="([^"]*)")re");
  std::size_t links = 0, plots = 0;
  for (auto it = std::sregex_iterator(page.begin(), page.end(), link); it != std::sregex_iterator();
       ++it) {
    const std::string h = unescape((*it)[1]);
    EXPECT_EQ(h.find("://"), std::string::npos) << "nothing outside the run folders: " << h;
    ASSERT_FALSE(h.empty());
    EXPECT_NE(h[0], '/') << "relative links keep the page and the runs movable together: " << h;
    const auto target = page_file.parent_path() / url_decode(h);
    EXPECT_TRUE(std::filesystem::exists(target)) << h << " -> " << target;
    ++links;
    if (h.size() > 4 && h.substr(h.size() - 4) == ".svg") ++plots;
  }
  EXPECT_GE(plots, results.size()) << "at least the plot with the watchdog per row";
  EXPECT_GE(links, 3 * results.size());

  // No external resource: no src= attribute, no stylesheet link, no fetch.
  EXPECT_EQ(page.find(" src="), std::string::npos);
  EXPECT_EQ(page.find("<link"), std::string::npos);
  EXPECT_EQ(page.find("fetch("), std::string::npos);
  // The script sorts and filters; every row shows its replay command with its run folder.
  EXPECT_NE(page.find("function sortBy(col)"), std::string::npos);
  EXPECT_NE(page.find("addEventListener('click'"), std::string::npos);
  EXPECT_NE(page.find("id=\"filter\""), std::string::npos);
  for (const auto& r : results) {
    // Shell-quoted (the folder has a blank), then HTML-escaped.
    EXPECT_NE(page.find("vigil-view --replay &#39;" + r.with.dir.string() + "&#39;"),
              std::string::npos)
        << r.with.dir;
  }
  // Each row links its replay in the one vigil-view --replay-root that the top of the page names:
  // the run's folder below that root, a run folder (with trace.csv).
  const std::regex top(
      R"re(<p id="replay-server">Replays: start <code>vigil-view --replay-root &#39;([^&]+)&#39; --port 8031</code>)re");
  std::smatch tm;
  ASSERT_TRUE(std::regex_search(page, tm, top)) << "the one command, shell-quoted, at the top";
  const std::filesystem::path root = tm[1].str();
  EXPECT_EQ(root, o.out_dir);
  const std::regex replay(
      R"re(<a class="replay" href="http://127\.0\.0\.1:8031/\?run=([^"]+)">replay</a>)re");
  std::set<std::string> replayed;
  for (auto it = std::sregex_iterator(page.begin(), page.end(), replay);
       it != std::sregex_iterator(); ++it) {
    const std::string run = url_decode(unescape((*it)[1]));
    EXPECT_TRUE(std::filesystem::is_regular_file(root / run / "trace.csv")) << run;
    replayed.insert(run);
  }
  EXPECT_EQ(replayed.size(), results.size()) << "one replay link per row";
  for (const auto& r : results)
    EXPECT_TRUE(replayed.count(r.scenario.name + "/with")) << r.scenario.name;
  EXPECT_EQ(page.find("?run=run%20folder"), std::string::npos)
      << "names are below the root, not the root's path";
  // Numeric cells sort as numbers.
  EXPECT_NE(page.find("<td class=\"num\" data-sort=\"0\">0</td>"), std::string::npos);
}

TEST(SummaryHtml, EscapesNamesAndShowsMissingValuesAsDashes) {
  nlohmann::json j;
  j["command"] = "x";
  j["rows"] = nlohmann::json::array();
  j["rows"].push_back({{"name", "a<b>&\"c\""},
                       {"verdict", "ERROR"},
                       {"reasons", {"run failed: <crash>"}},
                       {"contacts_with_watchdog", nullptr}});
  const std::string page = vs::summary_html(j, "/tmp/x/summary.html");
  EXPECT_EQ(page.find("a<b>"), std::string::npos);
  EXPECT_NE(page.find("a&lt;b&gt;&amp;&quot;c&quot;"), std::string::npos);
  EXPECT_NE(page.find("run failed: &lt;crash&gt;"), std::string::npos);
  EXPECT_NE(page.find("<td class=\"num\" data-sort=\"\">–</td>"), std::string::npos);
  EXPECT_EQ(page.find("<a href"), std::string::npos) << "no run, no link";
}

// In a real browser, when Debian's chromium is there: the script runs, filters and sorts (the
// page's own #q= / #sort= view parameters, read back from the DOM after the script ran).
TEST(SummaryHtml, SortsAndFiltersInHeadlessChromium) {
  if (std::system("command -v chromium >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "chromium is not installed";
  TempDir d;
  nlohmann::json j;
  j["command"] = "t";
  j["rows"] = nlohmann::json::array();
  const std::vector<std::pair<std::string, int>> rows{
      {"b.slow", 3}, {"a.fast", 12}, {"c.fast", 0}, {"d.none", -1}};
  for (const auto& [name, contacts] : rows) {
    nlohmann::json r{{"name", name}, {"verdict", contacts > 5 ? "FAIL" : "PASS"}};
    r["contacts_without_watchdog"] =
        contacts < 0 ? nlohmann::json(nullptr) : nlohmann::json(contacts);
    j["rows"].push_back(r);
  }
  const auto page = d.write("page.html", vs::summary_html(j, d.path() / "page.html"));
  const auto dom = [&](const std::string& fragment) {
    const auto out = d.path() / "dom.html";
    const std::string cmd =
        "timeout 120 chromium --headless --no-sandbox --disable-gpu --dump-dom 'file://" +
        page.string() + "#" + fragment + "' > '" + out.string() + "' 2>/dev/null";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return slurp(out);
  };
  const auto order = [](const std::string& html) {
    std::string names;
    const std::regex row(
        R"re(<tr class="[A-Z]+" data-verdict="[A-Z]+" data-name="([^"]+)"( style="display: none;")?)re");
    for (auto it = std::sregex_iterator(html.begin(), html.end(), row);
         it != std::sregex_iterator(); ++it) {
      names += (*it)[1].str() + ((*it)[2].matched ? "(hidden) " : " ");
    }
    return names;
  };
  const std::string plain = dom("");
  EXPECT_NE(plain.find("4 of 4 shown"), std::string::npos) << "the script ran";
  EXPECT_EQ(order(plain), "b.slow a.fast c.fast d.none ");
  // Column 6: contacts without. Ascending as numbers (12 after 3), the missing value last.
  EXPECT_EQ(order(dom("sort=6")), "c.fast b.slow a.fast d.none ");
  EXPECT_EQ(order(dom("sort=6&desc")), "a.fast b.slow c.fast d.none ");
  const std::string fast = dom("q=fast");
  EXPECT_NE(fast.find("2 of 4 shown"), std::string::npos);
  EXPECT_EQ(order(fast), "b.slow(hidden) a.fast c.fast d.none(hidden) ");
  EXPECT_NE(dom("verdict=FAIL").find("1 of 4 shown"), std::string::npos);
}
