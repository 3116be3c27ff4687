#include "eval/run_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <iomanip>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/affordance.h"
#include "core/atomic_file.h"
#include "core/csv_file.h"
#include "core/json_file.h"
#include "core/progress.h"
#include "eval/html_page.h"

namespace affctx::eval {
namespace {

namespace fs = std::filesystem;

std::string fixed(double value, int digits) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << value;
  return out.str();
}

std::string note(const std::string& text) { return "<p class=\"note\">" + text + "</p>\n"; }
std::string warning(const std::string& text) { return "<p class=\"warning\">" + text + "</p>\n"; }

// A two-column table of facts; rows whose value is empty are left out.
std::string facts_table(const std::vector<std::pair<std::string, std::string>>& rows) {
  std::string out = "<table class=\"facts\">\n";
  for (const auto& [key, value] : rows)
    if (!value.empty()) out += "<tr><td>" + html_escape(key) + "</td><td>" + html_escape(value) + "</td></tr>\n";
  return out + "</table>\n";
}

// A JSON value as the facts table shows it ("" when absent).
std::string text_of(const nlohmann::json& object, const std::string& key) {
  if (!object.is_object() || !object.contains(key) || object[key].is_null()) return "";
  const nlohmann::json& v = object[key];
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) return fixed(v.get<double>(), 2);
  return v.dump();
}

std::string run_section(const fs::path& run_dir) {
  std::string html;
  const fs::path run_json = run_dir / "run.json";
  if (fs::exists(run_json)) {
    const nlohmann::json run = read_json_file(run_json, "run facts");
    const nlohmann::json machine = run.value("machine", nlohmann::json::object());
    std::string seconds = text_of(run, "seconds");
    if (run.contains("seconds") && run["seconds"].is_number())
      seconds = format_duration(run["seconds"].get<double>()) + " (" + fixed(run["seconds"].get<double>(), 0) + " s)";
    std::string iterations = text_of(run, "iterations");
    if (!text_of(run, "total_iterations").empty()) iterations += " of " + text_of(run, "total_iterations");
    std::string ranks = text_of(run, "ranks");
    if (!text_of(run, "threads_per_rank").empty()) ranks += " x " + text_of(run, "threads_per_rank") + " thread(s)";
    std::string memory = text_of(machine, "memory_gib");
    if (!memory.empty()) memory += " GiB";
    html += facts_table({{"status", text_of(run, "status")},
                         {"started", text_of(run, "started")},
                         {"finished", text_of(run, "finished")},
                         {"iterations", iterations},
                         {"wall time", seconds},
                         {"images/s (all ranks)", text_of(run, "images_per_second")},
                         {"ranks", ranks},
                         {"effective batch", text_of(run, "effective_batch")},
                         {"peak memory (MiB, rank 0)", text_of(run, "peak_rss_mib")},
                         {"CPU", text_of(machine, "cpu")},
                         {"cores", text_of(machine, "cores")},
                         {"memory", memory},
                         {"host", text_of(machine, "host")},
                         {"affctx", text_of(run, "affctx_version")},
                         {"folder", fs::absolute(run_dir).string()}});
  } else {
    html += facts_table({{"folder", fs::absolute(run_dir).string()}});
    html += note("No run.json in this folder (trained by an older affctx, or not trained here): the machine and the "
                 "timings are unknown.");
  }
  const fs::path config = run_dir / "config.yaml";
  if (fs::exists(config)) {
    const std::string text = read_file_bytes(config, "the run's config");
    const auto lines = std::count(text.begin(), text.end(), '\n');
    html += "<details><summary>config.yaml (" + std::to_string(lines) + " lines, every key resolved)</summary><pre>" +
            html_escape(text) + "</pre></details>\n";
  }
  return html;
}

std::string training_section(const RunReportInput& input) {
  if (input.training_panels.empty())
    return note(input.training_note.empty() ? "No loss log (loss.csv) in this folder." : html_escape(input.training_note));
  std::string html;
  try {
    html += panel_grid(plot_panels_svg(input.training_panels, "training"));
  } catch (const PlotError& e) {
    html += warning("The curves were not drawn: " + html_escape(e.what()));
  }
  if (!input.training_note.empty()) html += note(html_escape(input.training_note));
  return html;
}

// Each affordance's per-frame weighted F-measures (per_image.csv) as a histogram of ten bins over [0, 1].
std::vector<PlotPanel> score_histograms(const fs::path& per_image_csv) {
  const std::vector<CsvRow> rows = read_csv_rows(per_image_csv, "per-image scores");
  if (rows.empty()) return {};
  const std::vector<std::string>& header = rows.front().fields;
  std::vector<PlotPanel> panels;
  for (int a = 1; a <= kNumAffordances; ++a) {
    const std::string column = "fmeasure_" + std::string(affctx::affordance_keys()[a]);
    const auto it = std::find(header.begin(), header.end(), column);
    if (it == header.end()) continue;
    const size_t c = static_cast<size_t>(it - header.begin());
    std::vector<double> scores;
    for (size_t r = 1; r < rows.size(); ++r) {
      const std::vector<std::string>& fields = rows[r].fields;
      if (c >= fields.size() || fields[c].empty()) continue;
      try {
        scores.push_back(std::stod(fields[c]));
      } catch (const std::exception&) {
        throw std::runtime_error(rows[r].where + ": not a number in column " + column + ": \"" + fields[c] + "\"");
      }
    }
    if (scores.empty()) continue;
    std::vector<double> centres, counts(10, 0.0);
    for (int b = 0; b < 10; ++b) centres.push_back(0.05 + 0.1 * b);
    for (double s : scores) counts[static_cast<size_t>(std::clamp(static_cast<int>(s * 10.0), 0, 9))] += 1;
    std::vector<double> sorted = scores;
    std::sort(sorted.begin(), sorted.end());
    PlotPanel panel;
    panel.title = std::string(affctx::affordance_names()[a]) + ": " + std::to_string(scores.size()) + " frames, median " +
                  fixed(sorted[(sorted.size() - 1) / 2], 3);
    panel.x_label = "weighted F-measure of the frame";
    panel.x_min = 0;
    panel.x_max = 1;
    panel.x_tick = 0.2;
    panel.y_label = "frames";
    const Rgb colour = affordance_colours_rgb()[a];
    char hex[8];
    std::snprintf(hex, sizeof(hex), "#%02x%02x%02x", colour[0], colour[1], colour[2]);
    panel.series.push_back({"", centres, counts, hex, 2.0, false, /*steps=*/true});
    panels.push_back(panel);
  }
  return panels;
}

std::string evaluation_section(const RunReportInput& input) {
  const fs::path eval_dir = input.run_dir / "eval";
  if (!fs::exists(eval_dir / "scores.json"))
    return note("Not evaluated yet: <code>affctx eval --run " + html_escape(input.run_dir.string()) +
                "</code> writes eval/ and this page again.");
  const EvaluatedRun run = read_evaluated_run(input.run_dir);
  std::vector<std::string> tables = {"fmeasure"};
  if (run.ranked) tables.push_back("ranked");
  std::string html = markdown_to_html(render_tables(input.published, {run}, TableFormat::markdown, tables));
  const nlohmann::json scores = read_json_file(eval_dir / "scores.json", "evaluation scores");
  const nlohmann::json timing = scores.value("timing", nlohmann::json::object());
  if (timing.contains("inference_images_per_second") && timing["inference_images_per_second"].is_number())
    html += note("Inference: " + fixed(timing["inference_images_per_second"].get<double>(), 2) + " images/s over " +
                 std::to_string(run.images) + " frames.");
  const fs::path accuracy = eval_dir / "detection_accuracy.csv";
  if (fs::exists(accuracy)) {
    std::string markdown = "### Detection accuracy (class-aware detector)\n\n";
    const std::vector<CsvRow> rows = read_csv_rows(accuracy, "detection accuracy");
    for (size_t r = 0; r < rows.size(); ++r) {
      markdown += "|";
      for (const std::string& field : rows[r].fields) markdown += " " + field + " |";
      markdown += "\n";
      if (r == 0) {
        markdown += "|";
        for (size_t c = 0; c < rows[r].fields.size(); ++c) markdown += c == 0 ? "---|" : "---:|";
        markdown += "\n";
      }
    }
    html += markdown_to_html(markdown);
  }
  const fs::path per_image = eval_dir / "per_image.csv";
  if (fs::exists(per_image)) {
    const std::vector<PlotPanel> histograms = score_histograms(per_image);
    if (!histograms.empty()) {
      html += "<h3>Per-frame scores</h3>\n" +
              note("How the frames' weighted F-measures spread, per affordance (frames where it is present).");
      try {
        html += panel_grid(plot_panels_svg(histograms, "scores"));
      } catch (const PlotError& e) {
        html += warning("The histograms were not drawn: " + html_escape(e.what()));
      }
    }
  }
  return html;
}

std::string gallery_section(const fs::path& run_dir) {
  const fs::path eval_dir = run_dir / "eval", gallery = eval_dir / "gallery.json";
  if (!fs::exists(gallery))
    return note("No gallery: <code>affctx eval</code> writes one (eval/gallery.json) with each affordance's best, "
                "median and worst test frame.");
  const nlohmann::json json = read_json_file(gallery, "gallery");
  if (!json.contains("entries") || !json["entries"].is_array())
    throw std::runtime_error(gallery.string() + ": no \"entries\" array");
  std::map<std::string, std::vector<nlohmann::json>> by_affordance;
  for (const nlohmann::json& entry : json["entries"]) {
    if (!entry.is_object() || !entry.contains("affordance") || !entry["affordance"].is_string())
      throw std::runtime_error(gallery.string() + ": an entry without a string \"affordance\"");
    by_affordance[entry["affordance"].get<std::string>()].push_back(entry);
  }
  std::string html = note("Each affordance's best, median and worst test frame by its weighted F-measure: input | "
                          "prediction | ground truth, in the paper's colours. Click a picture to enlarge it.");
  for (int a = 1; a <= kNumAffordances; ++a) {
    const auto it = by_affordance.find(std::string(affctx::affordance_keys()[a]));
    if (it == by_affordance.end()) continue;
    html += "<h3>" + html_escape(std::string(affctx::affordance_names()[a])) + "</h3>\n<div class=\"gallery-row\">\n";
    for (const nlohmann::json& entry : it->second) {
      const std::string pick = entry.value("pick", ""), image = entry.value("image", ""),
                        file = entry.value("file", "");
      const double score = entry.contains("fmeasure") && entry["fmeasure"].is_number()
                               ? entry["fmeasure"].get<double>()
                               : std::nan("");
      const std::string caption = pick + ": " + fixed(score, 3) + " - " + image;
      html += "<figure class=\"shot\">";
      if (!file.empty() && fs::exists(eval_dir / file))
        html += inline_image(read_file_bytes(eval_dir / file, "a gallery picture"), "image/jpeg", caption);
      else
        html += warning("missing " + html_escape((eval_dir / file).string()));
      html += "<figcaption>" + html_escape(caption) + "</figcaption></figure>\n";
    }
    html += "</div>\n";
  }
  return html;
}

}  // namespace

std::vector<ReportSection> run_sections(const RunReportInput& input) {
  if (input.run_dir.empty()) return {};
  if (!fs::is_directory(input.run_dir)) throw std::runtime_error("report: no run folder " + input.run_dir.string());
  return {{"run", "The run", run_section(input.run_dir)},
          {"training", "Training", training_section(input)},
          {"evaluation", "Evaluation", evaluation_section(input)},
          {"gallery", "Gallery", gallery_section(input.run_dir)}};
}

std::string run_report_html(const RunReportInput& input) {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof(stamp), "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  std::string name = "trials";
  if (!input.run_dir.empty()) {
    fs::path folder = fs::absolute(input.run_dir).lexically_normal();
    if (folder.filename().empty()) folder = folder.parent_path();  // "runs/x/" names x
    name = folder.filename().string();
  }
  HtmlPage page("affctx: " + name, std::string("made ") + stamp);
  for (const ReportSection& s : run_sections(input)) page.add_section(s.id, s.heading, s.html);
  for (const ReportSection& s : input.extra_sections) page.add_section(s.id, s.heading, s.html);
  return page.text();
}

void write_report(const std::string& html, const fs::path& path) { write_file_atomically(path, html); }

}  // namespace affctx::eval
