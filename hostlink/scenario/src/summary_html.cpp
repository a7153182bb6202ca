// The battery summary as one self-contained HTML page (inline CSS and script, nothing fetched):
// the totals, and the scenario table, sortable by any column and filterable by text and verdict,
// each row linking to its plots and run folders and showing its replay command
// (docs/reports/scenario-summary.md, "The page").
#include <cmath>
#include <cstdio>
#include <sstream>

#include "vigil/scenario/runner.hpp"
#include "vigil/text/html.hpp"

namespace vigil::scenario {

using vigil::text::html_escape;
using vigil::text::url_path_escape;

namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

/// A JSON value as cell text; null is "–".
std::string text(const json& v) {
  if (v.is_null()) return "–";
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_number_float()) {
    char b[32];
    std::snprintf(b, sizeof b, "%.1f", v.get<double>());
    return b;
  }
  return v.dump();
}

/// The sort key of a cell: numbers sort as numbers, "–" (no value) last.
std::string sort_key(const json& v) {
  if (v.is_number()) return v.dump();
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  return "";
}

/// The port of the replay links (vigil-view's default).
constexpr int kReplayPort = 8031;

/// href from the page's folder to a file.
std::string href(const fs::path& target, const fs::path& page_dir) {
  std::error_code ec;
  fs::path rel = fs::relative(fs::absolute(target, ec), page_dir, ec);
  if (ec || rel.empty()) rel = fs::absolute(target, ec);
  return url_path_escape(rel.generic_string());
}

/// Single-quoted for a POSIX shell (the replay command is copied into a terminal).
std::string shell_quote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of(
                        "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789/._-+=:") ==
                        std::string::npos) {
    return s;
  }
  std::string o = "'";
  for (const char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

const json& field(const json& row, const char* run, const char* key) {
  static const json kNull;
  if (!row.contains(run) || !row[run].contains(key)) return kNull;
  return row[run][key];
}

constexpr const char* kStyle = R"(
body{font:14px/1.4 system-ui,sans-serif;margin:1.5em;color:#222}
h1{font-size:1.4em;margin:0 0 .3em}
.totals{border-collapse:collapse;margin:.8em 0}
.totals td{padding:2px 10px 2px 0}
.controls{margin:1em 0;display:flex;gap:1em;align-items:center}
.controls input{width:22em;padding:3px}
table.battery{border-collapse:collapse;width:100%}
table.battery th,table.battery td{border:1px solid #ccc;padding:3px 6px;text-align:left;vertical-align:top}
table.battery th{background:#f0f0f0;cursor:pointer;user-select:none;white-space:nowrap;position:sticky;top:0}
table.battery th[aria-sort=ascending]::after{content:" \25B2"}
table.battery th[aria-sort=descending]::after{content:" \25BC"}
td.num{text-align:right;font-variant-numeric:tabular-nums}
tr.PASS td.verdict{background:#dff3df}
tr.FAIL td.verdict{background:#f8d7d7;font-weight:bold}
tr.ERROR td.verdict{background:#fde9c4;font-weight:bold}
code{font-size:12px;background:#f6f6f6;padding:1px 3px}
button.copy{font-size:11px;margin-left:4px}
.why{color:#933;font-size:12px}
)";

// Sorting: click a header (again: reverse). Cells with data-sort sort as numbers, empty keys
// last; others as text. Filtering: every word of the text box must occur in the row; the
// verdict box keeps one verdict. The URL's #fragment can set all three.
constexpr const char* kScript = R"(
(function(){
  var table=document.getElementById('battery');
  var body=table.tBodies[0];
  var heads=table.tHead.rows[0].cells;
  function key(row,col){
    var c=row.cells[col];
    if(c.hasAttribute('data-sort')){var s=c.getAttribute('data-sort');return s===''?null:parseFloat(s);}
    return c.textContent.trim().toLowerCase();
  }
  function sortBy(col){
    var th=heads[col];
    var dir=th.getAttribute('aria-sort')==='ascending'?-1:1;
    for(var i=0;i<heads.length;i++)heads[i].removeAttribute('aria-sort');
    th.setAttribute('aria-sort',dir>0?'ascending':'descending');
    var rows=Array.prototype.slice.call(body.rows);
    rows.sort(function(a,b){
      var x=key(a,col),y=key(b,col);
      if(x===null&&y===null)return 0;
      if(x===null)return 1;
      if(y===null)return -1;
      return (x<y?-1:x>y?1:0)*dir;
    });
    rows.forEach(function(r){body.appendChild(r);});
  }
  for(var i=0;i<heads.length;i++)(function(i){heads[i].addEventListener('click',function(){sortBy(i);});})(i);
  var text=document.getElementById('filter'),verdict=document.getElementById('verdict');
  var shown=document.getElementById('shown');
  function filter(){
    var words=text.value.toLowerCase().split(/\s+/).filter(function(w){return w;});
    var v=verdict.value,n=0;
    Array.prototype.forEach.call(body.rows,function(r){
      var t=r.textContent.toLowerCase();
      var ok=(!v||r.getAttribute('data-verdict')===v)&&words.every(function(w){return t.indexOf(w)>=0;});
      r.style.display=ok?'':'none';
      if(ok)n++;
    });
    shown.textContent=n+' of '+body.rows.length+' shown';
  }
  text.addEventListener('input',filter);
  verdict.addEventListener('change',filter);
  document.querySelectorAll('button.copy').forEach(function(b){
    b.addEventListener('click',function(){
      var cmd=b.previousElementSibling.textContent;
      if(navigator.clipboard)navigator.clipboard.writeText(cmd);
    });
  });
  window.vigilBattery={sortBy:sortBy,filter:filter};
  // A view can be linked: #q=WORDS&verdict=FAIL&sort=COLUMN[&desc] (columns count from 0).
  var h=new URLSearchParams(location.hash.slice(1));
  if(h.get('q'))text.value=h.get('q');
  if(h.get('verdict'))verdict.value=h.get('verdict');
  filter();
  var c=parseInt(h.get('sort'),10);
  if(c>=0&&c<heads.length){sortBy(c);if(h.has('desc'))sortBy(c);}
})();
)";

}  // namespace

std::string summary_html(const json& j, const fs::path& page_file) {
  std::error_code ec;
  const fs::path page_dir = fs::absolute(page_file, ec).parent_path();
  // The replay links: run folders are <out>/<scenario>/{with,without}; one vigil-view
  // --replay-root <out> serves them all, by their path below <out>.
  const auto replay_dir = [&](const json& r) -> const json& {
    return field(r, "with_watchdog", "dir").is_string() ? field(r, "with_watchdog", "dir")
                                                        : field(r, "without_watchdog", "dir");
  };
  fs::path runs_root;
  for (const json& r : j.value("rows", json::array())) {
    if (!replay_dir(r).is_string()) continue;
    runs_root = fs::absolute(replay_dir(r).get<std::string>(), ec)
                    .lexically_normal()
                    .parent_path()
                    .parent_path();
    break;
  }
  const auto run_name = [&](const json& dir) {
    if (runs_root.empty() || !dir.is_string()) return std::string();
    const fs::path rel =
        fs::absolute(dir.get<std::string>(), ec).lexically_normal().lexically_relative(runs_root);
    const std::string n = rel.generic_string();
    return n.empty() || n.rfind("..", 0) == 0 ? std::string() : n;
  };
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<title>Vigil scenario battery</title>\n<style>" << kStyle << "</style>\n</head>\n<body>\n"
    << "<h1>Vigil scenario battery</h1>\n"
    << "<p>Command: <code>" << html_escape(text(j.value("command", json())))
    << "</code>, wall time " << html_escape(text(j.value("wall_time_s", json()))) << " s.</p>\n"
    << "<table class=\"totals\">\n"
    << "<tr><td>scenarios</td><td>" << html_escape(text(j.value("scenarios", json()))) << " ("
    << html_escape(text(j.value("dangerous_scenarios", json()))) << " dangerous)</td></tr>\n"
    << "<tr><td>verdicts</td><td id=\"verdicts\">" << html_escape(text(j.value("passed", json())))
    << " PASS, " << html_escape(text(j.value("failed", json()))) << " FAIL, "
    << html_escape(text(j.value("errors", json()))) << " ERROR</td></tr>\n"
    << "<tr><td>contacts with watchdog (cycles, all runs)</td><td>"
    << html_escape(text(j.value("contacts_with_watchdog", json()))) << "</td></tr>\n"
    << "<tr><td>scenarios with contacts without watchdog</td><td>"
    << html_escape(text(j.value("scenarios_with_contacts_without_watchdog", json())))
    << "</td></tr>\n"
    << "<tr><td>false stops</td><td>" << html_escape(text(j.value("false_stops", json())))
    << "</td></tr>\n"
    << "</table>\n"
    << "<div class=\"controls\"><input id=\"filter\" type=\"search\" placeholder=\"filter: words "
       "that the row "
       "must contain\" aria-label=\"filter\">"
    << "<select id=\"verdict\" aria-label=\"verdict\"><option value=\"\">all verdicts</option>"
       "<option>PASS</option><option>FAIL</option><option>ERROR</option></select>"
    << "<span id=\"shown\"></span></div>\n";
  if (!runs_root.empty()) {
    o << "<p id=\"replay-server\">Replays: start <code>vigil-view --replay-root "
      << html_escape(shell_quote(runs_root.string())) << " --port " << kReplayPort
      << "</code><button class=\"copy\" type=\"button\" title=\"copy the command\">copy</button> "
         "once; each row's "
         "<em>replay</em> link then opens that run in it (http://127.0.0.1:"
      << kReplayPort << "/ lists them all).</p>\n";
  }

  static constexpr const char* kHeads[] = {"scenario",
                                           "danger",
                                           "input",
                                           "speed [%]",
                                           "link",
                                           "contacts with",
                                           "contacts without",
                                           "min clear. with [mm]",
                                           "min clear. without [mm]",
                                           "closest pair (with)",
                                           "e-stops",
                                           "speed req.",
                                           "warnings",
                                           "verdict",
                                           "run [s]",
                                           "plots and runs",
                                           "replay"};
  o << "<table class=\"battery\" id=\"battery\">\n<thead><tr>";
  for (const char* h : kHeads) o << "<th>" << html_escape(h) << "</th>";
  o << "</tr></thead>\n<tbody>\n";

  const auto num = [&](const json& v) {
    o << "<td class=\"num\" data-sort=\"" << sort_key(v) << "\">" << html_escape(text(v))
      << "</td>";
  };
  for (const json& r : j.value("rows", json::array())) {
    const std::string verdict = r.value("verdict", "");
    o << "<tr class=\"" << html_escape(verdict) << "\" data-verdict=\"" << html_escape(verdict)
      << "\" data-name=\"" << html_escape(r.value("name", "")) << "\">";
    o << "<td>" << html_escape(r.value("name", "")) << "</td>";
    o << "<td>" << (r.value("danger", false) ? "yes" : "no") << "</td>";
    o << "<td>" << html_escape(r.value("input", "")) << "</td>";
    num(r.value("speed_pct", json()));
    o << "<td>" << html_escape(r.value("link", "")) << "</td>";
    num(r.value("contacts_with_watchdog", json()));
    num(r.value("contacts_without_watchdog", json()));
    num(r.value("min_true_clearance_mm_with", json()));
    num(r.value("min_true_clearance_mm_without", json()));
    o << "<td>" << html_escape(text(field(r, "with_watchdog", "min_true_clearance_pair")))
      << "</td>";
    num(r.value("estops", json()));
    num(r.value("speed_requests", json()));
    num(r.value("warnings", json()));
    o << "<td class=\"verdict\">" << html_escape(verdict);
    const json reasons = r.value("reasons", json::array());
    if (!reasons.empty()) {
      o << "<div class=\"why\">";
      for (std::size_t i = 0; i < reasons.size(); ++i)
        o << (i ? "; " : "") << html_escape(text(reasons[i]));
      o << "</div>";
    }
    o << "</td>";
    num(field(r, "with_watchdog", "wall_s"));

    o << "<td>";
    bool first = true;
    const auto link = [&](const json& target, const char* label) {
      if (!target.is_string() || target.get<std::string>().empty()) return;
      o << (first ? "" : " · ") << "<a href=\""
        << html_escape(href(target.get<std::string>(), page_dir)) << "\">" << label << "</a>";
      first = false;
    };
    link(field(r, "with_watchdog", "plot"), "plot with");
    link(field(r, "without_watchdog", "plot"), "plot without");
    link(field(r, "with_watchdog", "dir"), "run with");
    link(field(r, "without_watchdog", "dir"), "run without");
    o << "</td><td>";
    if (const json& dir = replay_dir(r); dir.is_string()) {
      if (const std::string name = run_name(dir); !name.empty()) {
        o << "<a class=\"replay\" href=\"http://127.0.0.1:" << kReplayPort
          << "/?run=" << html_escape(url_path_escape(name)) << "\">replay</a> ";
      }
      o << "<code class=\"replay\">vigil-view --replay "
        << html_escape(shell_quote(fs::absolute(dir.get<std::string>(), ec).string())) << "</code>"
        << "<button class=\"copy\" type=\"button\" title=\"copy the command\">copy</button>";
    }
    o << "</td></tr>\n";
  }
  o << "</tbody>\n</table>\n<script>" << kScript << "</script>\n</body>\n</html>\n";
  return o.str();
}

}  // namespace vigil::scenario
