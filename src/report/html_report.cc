#include "report/html_report.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "config/document.h"
#include "report/check.h"
#include "report/plots.h"
#include "report/robustness.h"
#include "report/run_report.h"
#include "report/table.h"
#include "runner/scene_source.h"
#include "util/error.h"
#include "util/files.h"

namespace evalrun {
namespace {

using nlohmann::json;

// Inline, so the page needs nothing but itself and its images.
constexpr const char* kStyle = R"(
body{font-family:system-ui,sans-serif;margin:0;color:#222;background:#fafafa}
header{background:#234;color:#fff;padding:14px 24px}header h1{margin:0 0 4px;font-size:22px}
header p{margin:0;opacity:.85}nav{margin-top:8px}nav a{color:#cde;margin-right:14px}
main{padding:8px 24px 40px;max-width:1400px}section{margin-top:26px}
h2{border-bottom:2px solid #234;padding-bottom:4px}h3{margin:18px 0 6px}
table{border-collapse:collapse;margin:6px 0;background:#fff;font-size:13px}
th,td{border:1px solid #ddd;padding:3px 8px;vertical-align:top}th{background:#eef;cursor:pointer}
td.num,th.num{text-align:right;font-variant-numeric:tabular-nums}
table.kv th{text-align:left;cursor:default}
p.legend,p.note{font-size:13px;color:#444;max-width:1000px}
.plots{display:flex;flex-wrap:wrap;gap:10px}.plots svg{width:560px;height:auto;background:#fff;border:1px solid #ddd}
.cards{display:flex;flex-wrap:wrap;gap:10px}
.card{background:#fff;border:1px solid #ccc;border-radius:4px;padding:6px;width:600px;font-size:12px}
.card img{width:110px;height:auto;margin-right:3px;border:1px solid #eee;vertical-align:top}
.card .big{width:240px}.card code{font-size:11px;word-break:break-all}
.bad{color:#b00}.muted{color:#777}
#trial-controls select,#trial-controls button{margin-right:8px}
td.heat{text-align:right;min-width:28px}span.heat{display:block;padding:1px 4px}.wide{overflow-x:auto;max-width:100%}
)";

// Sortable tables and the paged, filtered trial table; no libraries.
constexpr const char* kScript = R"(
function cellKey(td){const v=parseFloat(td.textContent);return isNaN(v)?null:v;}
function sortTable(table,col,th){
  const asc=th.dataset.order!=='asc';th.dataset.order=asc?'asc':'desc';
  const body=table.tBodies[0];const rows=Array.from(body.rows);
  rows.sort((a,b)=>{const x=cellKey(a.cells[col]),y=cellKey(b.cells[col]);
    let c=(x!==null&&y!==null)?x-y:(x!==null?-1:(y!==null?1:a.cells[col].textContent.localeCompare(b.cells[col].textContent)));
    return asc?c:-c;});
  rows.forEach(r=>body.appendChild(r));}
document.querySelectorAll('table.sortable').forEach(t=>{
  t.querySelectorAll('thead th').forEach((th,i)=>th.addEventListener('click',()=>sortTable(t,i,th)));});
(function(){
  const source=document.getElementById('trial-data');if(!source)return;
  const data=JSON.parse(source.textContent);const cols=data.columns;
  const coded=new Set(data.coded||[]);const strings=data.strings||[];
  const all=data.rows.map(r=>r.map((v,i)=>coded.has(i)?strings[v]:v));
  const pageSize=100;let page=0;let shown=all;
  const filters=['descriptor','object','condition','status'].map(name=>{
    const i=cols.indexOf(name);const sel=document.getElementById('filter-'+name);
    Array.from(new Set(all.map(r=>r[i]))).sort().forEach(v=>{const o=document.createElement('option');o.value=v;o.textContent=v;sel.appendChild(o);});
    sel.addEventListener('change',()=>{page=0;apply();});return [i,sel];});
  const body=document.querySelector('#trial-table tbody');const info=document.getElementById('trial-info');
  function apply(){shown=all.filter(r=>filters.every(([i,sel])=>sel.value===''||String(r[i])===sel.value));render();}
  function render(){body.textContent='';const pages=Math.max(1,Math.ceil(shown.length/pageSize));page=Math.min(page,pages-1);
    shown.slice(page*pageSize,(page+1)*pageSize).forEach(r=>{const tr=document.createElement('tr');
      r.forEach((v,i)=>{const td=document.createElement('td');td.textContent=v===null?'':v;if(typeof v==='number')td.className='num';tr.appendChild(td);});
      body.appendChild(tr);});
    info.textContent=shown.length+' of '+all.length+' trials, page '+(page+1)+' of '+pages;}
  document.getElementById('trial-prev').addEventListener('click',()=>{if(page>0){page--;render();}});
  document.getElementById('trial-next').addEventListener('click',()=>{page++;render();});
  apply();})();
)";

std::string Escape(const std::string& text) { return XmlEscape(text); }

// A JSON value as page text: strings bare, the rest as JSON.
std::string Text(const json& value) {
  return value.is_string() ? value.get<std::string>() : value.is_null() ? "" : value.dump();
}

// A trial's condition as the tables label it ("sigma_mm=2"); the axis keys gathered once.
class TrialConditionLabel {
 public:
  explicit TrialConditionLabel(const std::vector<SweepAxis>& sweep) : sweep_(sweep) {
    for (const SweepAxis& axis : sweep) keys_.push_back(axis.key);
  }
  std::string operator()(const TrialRow& row) const {
    json condition = json::object();
    for (size_t a = 0; a < sweep_.size() && a < row.condition.size(); ++a)
      condition[sweep_[a].key] = row.condition[a];
    return ConditionLabel(condition, keys_);
  }

 private:
  const std::vector<SweepAxis>& sweep_;
  std::vector<std::string> keys_;
};

// The run's context, from its manifest (what it has of these keys).
std::string ContextSection(const json& manifest) {
  std::string html = "<table class=\"kv\"><tbody>\n";
  const std::pair<const char*, const char*> keys[] = {{"config_path", "config"},
                                                      {"config_hash", "config hash"},
                                                      {"inputs_hash", "inputs hash"},
                                                      {"evalrun_version", "evalrun version"},
                                                      {"git_revision", "git revision"},
                                                      {"build_type", "build"},
                                                      {"compiler", "compiler"},
                                                      {"host", "host"},
                                                      {"threads", "threads"},
                                                      {"start_time", "started"},
                                                      {"end_time", "ended"},
                                                      {"wall_seconds", "wall seconds"},
                                                      {"test_cases", "test cases"},
                                                      {"trials", "trials"},
                                                      {"shard", "shard"},
                                                      {"command_line", "command line"}};
  for (const auto& [key, title] : keys) {
    const auto found = manifest.find(key);
    if (found == manifest.end()) continue;
    const std::string value =
        found->is_number_float() ? fmt::format("{:.1f}", found->get<double>()) : Text(*found);
    html += "<tr><th>" + Escape(title) + "</th><td>" + Escape(value) + "</td></tr>\n";
  }
  html += "</tbody></table>\n";
  const auto caps = manifest.find("wall_clock_caps");
  if (caps != manifest.end() && caps->is_array() && !caps->empty())
    html += "<p class=\"bad\">Wall-clock caps: results may depend on the machine's load: " +
            Escape(caps->dump()) + "</p>\n";
  return "<section id=\"context\"><h2>Run</h2>\n" + html + "</section>\n";
}

std::string PlotsSection(const json& summary) {
  const std::vector<PlotSpec> plots = SummaryPlots(summary);
  if (plots.empty()) return "";
  std::string html = "<section id=\"plots\"><h2>Plots</h2>\n<div class=\"plots\">\n";
  for (const PlotSpec& plot : plots)
    html += "<figure id=\"plot-" + Escape(plot.file) + "\">" +
            PlotSvg(summary, plot.metric, plot.axis_key) + "</figure>\n";
  return html + "</div></section>\n";
}

// A corruption-suite run's leaderboard and severity curves (in place of the plots against the
// severity, one line per corruption and pipeline).
std::string RobustnessSection(const json& summary, const std::string& reference,
                              const std::string& source) {
  json robustness;
  try {
    robustness =
        MakeRobustness(summary, reference.empty() ? DefaultReference(summary) : reference, source);
  } catch (const InputError& e) {
    // The rest of the page holds without the scores; say why they are missing.
    return "<section id=\"robustness\"><h2>Corruption robustness</h2>\n<p class=\"note\">No "
           "scores: " +
           Escape(e.what()) + "</p></section>\n" + PlotsSection(summary);
  }
  std::string html =
      "<section id=\"robustness\"><h2>Corruption robustness</h2>\n<div class=\"wide\">" +
      RobustnessTables(robustness, TableFormat::kHtml) + "</div>\n<div class=\"plots\">\n";
  for (const auto& [file, svg] : RobustnessPlots(robustness))
    html += "<figure id=\"plot-" + Escape(file) + "\">" + svg + "</figure>\n";
  return html + "</div></section>\n";
}

// One confusion matrix as a heat map: each cell shaded by its share of its true object's row.
std::string ConfusionHtml(const json& matrix, const std::vector<std::string>& axis_order) {
  const auto objects = matrix.at("objects").get<std::vector<std::string>>();
  const auto counts = matrix.at("counts").get<std::vector<std::vector<size_t>>>();
  std::string html = "<h4>" + Escape(ConditionLabel(matrix.at("condition"), axis_order)) +
                     "</h4>\n<table><thead><tr><th>true \\ predicted</th>";
  for (const std::string& object : objects) html += "<th class=\"num\">" + Escape(object) + "</th>";
  html += "<th class=\"num\">none</th></tr></thead><tbody>\n";
  for (size_t t = 0; t < counts.size(); ++t) {
    size_t total = 0;
    for (size_t n : counts[t]) total += n;
    html += "<tr><th>" + Escape(t < objects.size() ? objects[t] : "none") + "</th>";
    for (size_t p = 0; p < counts[t].size(); ++p) {
      const double share = total == 0 ? 0 : static_cast<double>(counts[t][p]) / total;
      const char* hue = p == t ? "44,160,44" : "214,39,40";  // right answers green, errors red
      html += fmt::format(
          "<td class=\"heat\" style=\"background:rgba({},{:.2f});color:{}\">{}</td>", hue, share,
          share > 0.55 ? "#fff" : "#222", counts[t][p] == 0 ? "" : std::to_string(counts[t][p]));
    }
    html += "</tr>\n";
  }
  return "<div class=\"wide\">" + html + "</tbody></table></div>\n";
}

// Per object and condition, how often this pipeline recognised it.
std::string PerObjectHtml(const std::string& descriptor, const std::vector<TrialRow>& rows,
                          const std::vector<SweepAxis>& sweep) {
  const TrialConditionLabel condition_label(sweep);
  std::vector<std::string> objects, conditions;
  std::map<std::pair<std::string, std::string>, std::pair<size_t, size_t>> counts;
  std::map<std::string, std::pair<size_t, size_t>> overall;
  for (const TrialRow& row : rows) {
    if (row.descriptor != descriptor || row.detection || row.status == TrialStatus::kUnscored)
      continue;
    const std::string label = condition_label(row);
    if (std::find(objects.begin(), objects.end(), row.object) == objects.end())
      objects.push_back(row.object);
    if (std::find(conditions.begin(), conditions.end(), label) == conditions.end())
      conditions.push_back(label);
    auto& cell = counts[{row.object, label}];
    cell.first += row.correct;
    ++cell.second;
    overall[row.object].first += row.correct;
    ++overall[row.object].second;
  }
  Table table;
  table.header = {"object"};
  for (const std::string& c : conditions) table.header.push_back(Escape(c));
  table.header.push_back("all");
  table.right_align.assign(table.header.size(), true);
  table.right_align[0] = false;
  const auto rate = [](std::pair<size_t, size_t> c) {
    return c.second == 0
               ? std::string("–")
               : fmt::format("{:.1f} ({}/{})", 100.0 * c.first / c.second, c.first, c.second);
  };
  for (const std::string& object : objects) {
    std::vector<std::string> cells = {Escape(object)};
    for (const std::string& c : conditions) cells.push_back(rate(counts[{object, c}]));
    cells.push_back(rate(overall[object]));
    table.AddRow(std::move(cells));
  }
  return "<h4>Recognition rate (%) per object</h4>\n<div class=\"wide\">" + ToHtml(table) +
         "</div>\n";
}

constexpr size_t kMaxConfusions = 24;

// The sum of one pipeline's matrices, labelled "all"; null unless they share their objects.
json PooledConfusion(const std::vector<const json*>& matrices) {
  if (matrices.empty()) return nullptr;
  json pooled = *matrices.front();
  pooled["condition"] = json::object();  // labelled "all"
  auto counts = pooled.at("counts").get<std::vector<std::vector<size_t>>>();
  for (size_t m = 1; m < matrices.size(); ++m) {
    if (matrices[m]->at("objects") != pooled.at("objects")) return nullptr;
    const auto more = matrices[m]->at("counts").get<std::vector<std::vector<size_t>>>();
    if (more.size() != counts.size()) return nullptr;
    for (size_t t = 0; t < counts.size(); ++t) {
      if (more[t].size() != counts[t].size()) return nullptr;
      for (size_t p = 0; p < counts[t].size(); ++p) counts[t][p] += more[t][p];
    }
  }
  pooled["counts"] = counts;
  return pooled;
}

std::string PipelinesSection(const json& confusion, const std::vector<std::string>& descriptors,
                             const std::vector<TrialRow>& rows,
                             const std::vector<SweepAxis>& sweep) {
  std::vector<std::string> axis_order;
  for (const SweepAxis& axis : sweep) axis_order.push_back(axis.key);
  std::string html = "<section id=\"pipelines\"><h2>Per pipeline</h2>\n";
  for (const std::string& descriptor : descriptors) {
    html += "<h3 id=\"pipeline-" + Escape(descriptor) + "\">" + Escape(descriptor) + "</h3>\n";
    html += PerObjectHtml(descriptor, rows, sweep);
    std::vector<const json*> matrices;
    for (const json& matrix : confusion.at("matrices"))
      if (matrix.at("descriptor") == descriptor) matrices.push_back(&matrix);
    html += "<details><summary>confusion matrices (true × predicted object)</summary>\n";
    // A corruption suite has 95 conditions: past a screenful, the matrix of all of them.
    if (const json pooled = PooledConfusion(matrices);
        matrices.size() > kMaxConfusions && !pooled.is_null()) {
      html += fmt::format(
          "<p class=\"legend\">All {} conditions together (<code>evalrun report DIR "
          "--confusion</code> gives each).</p>\n",
          matrices.size());
      html += ConfusionHtml(pooled, axis_order);
    } else {
      for (const json* matrix : matrices) html += ConfusionHtml(*matrix, axis_order);
    }
    html += "</details>\n";
  }
  return html + "</section>\n";
}

std::string Fixed(double value, int decimals) {
  return std::isnan(value) ? "–" : fmt::format("{:.{}f}", value, decimals);
}

std::string GallerySection(const Gallery& gallery, const std::vector<std::string>& descriptors,
                           const std::vector<SweepAxis>& sweep, const std::string& results_folder) {
  const TrialConditionLabel condition_label(sweep);
  std::string html =
      "<section id=\"gallery\"><h2>Failure gallery</h2>\n<p class=\"legend\">Per pipeline its "
      "worst "
      "trials: wrong answers first, then the largest pose errors. The first picture is the "
      "estimate (orange) beside the truth (green); then the colour, the depth (near red, far "
      "blue, black: none) and the mask the trial saw. <code>evalrun show</code> re-creates the "
      "view at full size.</p>\n";
  if (!gallery.note.empty()) html += "<p class=\"note\">" + Escape(gallery.note) + "</p>\n";
  for (size_t d = 0; d < descriptors.size() && d < gallery.rows.size(); ++d) {
    html += "<h3>" + Escape(descriptors[d]) + "</h3>\n<div class=\"cards\">\n";
    if (gallery.rows[d].empty()) html += "<p class=\"muted\">no trials</p>\n";
    for (const GalleryTrial& entry : gallery.rows[d]) {
      const TrialRow& row = *entry.row;
      html += "<div class=\"card\">";
      if (!entry.overlay.empty()) {
        html += "<img class=\"big\" src=\"images/" + Escape(entry.overlay) + "\" alt=\"estimate\">";
        for (const std::string* image : {&entry.rgb, &entry.depth, &entry.mask})
          html += "<img src=\"images/" + Escape(*image) + "\" alt=\"view\">";
      }
      html += fmt::format(
          "<div><b>trial {}</b> · {} · true {} · predicted {} · <span class=\"{}\">{}</span></div>"
          "<div>{} · rotation {} deg · translation {} mm · inliers {}</div>"
          "<div><code>evalrun show {} {}</code></div>",
          row.trial, Escape(condition_label(row)), Escape(row.object),
          Escape(row.predicted_object.empty() ? "nothing" : row.predicted_object),
          row.correct ? "" : "bad", Escape(entry.why), Escape(std::string(StatusName(row.status))),
          Fixed(row.rot_err_deg, 1), Fixed(row.trans_err_mm, 1), Fixed(row.inlier_fraction, 2),
          Escape(results_folder), row.trial);
      html += "</div>\n";
    }
    html += "</div>\n";
  }
  return html + "</section>\n";
}

// Every trial as one JSON blob (columns, then rows of values), which the page's script pages
// and filters: 50,000 rows stay fast because only a page is ever in the DOM.
std::string TrialsSection(const std::vector<TrialRow>& rows, const std::vector<SweepAxis>& sweep) {
  const TrialConditionLabel condition_label(sweep);
  // Three decimals are what a reader compares (trials.csv keeps every digit): a 95,000-trial
  // page is a third smaller.
  const auto number = [](double value) {
    return std::isnan(value) ? json(nullptr) : json(std::round(value * 1000) / 1000);
  };
  // Repeated strings (pipeline, condition, objects, status) as indices into one shared list,
  // which the page's script maps back.
  std::map<std::string, size_t> index;
  json strings = json::array();
  const auto code = [&](const std::string& text) {
    const auto [it, added] = index.emplace(text, strings.size());
    if (added) strings.push_back(text);
    return it->second;
  };
  json data = {
      {"columns",
       {"trial", "descriptor", "condition", "object", "predicted", "status", "correct", "pose_ok",
        "rot_err_deg", "trans_err_mm", "inlier_fraction", "t_feature_ms", "message"}},
      {"coded", {1, 2, 3, 4, 5}},
      {"rows", json::array()}};
  for (const TrialRow& row : rows) {
    if (row.detection) continue;
    data["rows"].push_back({row.trial, code(row.descriptor), code(condition_label(row)),
                            code(row.object), code(row.predicted_object),
                            code(std::string(StatusName(row.status))), row.correct ? 1 : 0,
                            row.pose_ok ? 1 : 0, number(row.rot_err_deg), number(row.trans_err_mm),
                            number(row.inlier_fraction), number(row.t_feature_ms), row.message});
  }
  data["strings"] = std::move(strings);
  // Invalid UTF-8 in a cell (an edited trials.csv) becomes U+FFFD rather than an error.
  const std::string dumped = data.dump(-1, ' ', false, json::error_handler_t::replace);
  // Inside <script> any "<" could start "</script" or "<!--": "\u003c" is the same JSON.
  std::string blob;
  blob.reserve(dumped.size());
  for (char c : dumped) blob += c == '<' ? std::string("\\u003c") : std::string(1, c);
  std::string html = "<section id=\"trials\"><h2>Trials</h2>\n<div id=\"trial-controls\">";
  for (const char* filter : {"descriptor", "object", "condition", "status"})
    html += fmt::format(
        "<label>{0} <select id=\"filter-{0}\"><option value=\"\">all</option></select></label> ",
        filter);
  html +=
      "<button id=\"trial-prev\">previous</button><button id=\"trial-next\">next</button>"
      "<span id=\"trial-info\"></span></div>\n<div class=\"wide\"><table "
      "id=\"trial-table\"><thead><tr>";
  for (const json& column : data["columns"])
    html += "<th>" + Escape(column.get<std::string>()) + "</th>";
  html += "</tr></thead><tbody></tbody></table></div>\n";
  html += "<script type=\"application/json\" id=\"trial-data\">" + blob + "</script>\n";
  return html + "</section>\n";
}

}  // namespace

HtmlReportResult WriteHtmlReport(const std::string& results_folder, const std::string& out_folder,
                                 const HtmlReportOptions& options) {
  const std::string manifest_path = results_folder + "/manifest.json";
  const json manifest = FileExists(manifest_path)
                            ? ParseJson(ReadFile(manifest_path), manifest_path)
                            : json::object();
  const std::string summary_path = results_folder + "/summary.json";
  const json summary = LoadSummary(summary_path);
  const SummaryPlan plan = PlanFromSummary(summary, summary_path);
  const std::vector<TrialRow> rows = ReadTrialsCsv(results_folder + "/trials.csv", plan.sweep);
  const std::string images = out_folder + "/images";
  std::error_code ec;
  std::filesystem::create_directories(images, ec);
  if (ec) throw InputError(images + ": cannot create this folder (" + ec.message() + ")");

  const Gallery gallery =
      MakeGallery(results_folder, rows, plan.descriptors, images, options.gallery);
  const std::string experiment = summary.value("experiment", std::string("run"));
  const bool suite = IsCorruptionSuite(summary);
  std::string html = "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>" +
                     Escape(experiment) + " – evalrun report</title>\n<style>" + kStyle +
                     "</style></head><body>\n";
  html += "<header><h1>" + Escape(experiment) + "</h1><p>evalrun report of " +
          Escape(results_folder) + "</p><nav><a href=\"#context\">run</a>" +
          (suite ? "<a href=\"#robustness\">robustness</a><a href=\"#summary\">summary</a>"
                 : "<a href=\"#summary\">summary</a><a href=\"#plots\">plots</a>") +
          "<a href=\"#pipelines\">per pipeline</a><a href=\"#gallery\">gallery</a><a "
          "href=\"#trials\">trials</a></nav></header>\n<main>\n";
  html += ContextSection(manifest);
  // A suite's leaderboard first: its summary is a 19 x 5 table per pipeline and metric.
  if (suite) html += RobustnessSection(summary, options.reference, summary_path);
  html += "<section id=\"summary\"><h2>Summary</h2>\n<div class=\"wide\">" +
          SummaryReport(summary, TableFormat::kHtml, options.tables) + "</div></section>\n";
  if (!suite) html += PlotsSection(summary);
  html += PipelinesSection(MakeConfusion(plan, rows), plan.descriptors, rows, plan.sweep);
  html += GallerySection(gallery, plan.descriptors, plan.sweep, results_folder);
  html += TrialsSection(rows, plan.sweep);
  html += "</main>\n<script>" + std::string(kScript) + "</script>\n</body></html>\n";

  HtmlReportResult result;
  result.index = out_folder + "/index.html";
  WriteFileAtomic(result.index, html);
  result.html_bytes = html.size();
  result.image_bytes = gallery.bytes;
  for (const auto& list : gallery.rows)
    for (const GalleryTrial& entry : list) result.images += entry.overlay.empty() ? 0 : 1;
  result.trials = rows.size();
  result.gallery_note = gallery.note;
  return result;
}

}  // namespace evalrun
