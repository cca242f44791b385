#include "app/compare_batch.h"

#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>

#include "core/error.h"
#include "core/parallel.h"
#include "io/atomic_file.h"
#include "io/batch_list.h"
#include "io/formats.h"
#include "io/json_schema.h"
#include "io/sha256.h"
#include "render/image_io.h"
#include "report/report.h"
#include "report/svg.h"

namespace anisofit::app {

namespace fs = std::filesystem;

namespace {

bool has_sample_extension(const fs::path& p) {
  try {
    format_from_path(p.string());
    return true;
  } catch (const Error&) {
    return false;
  }
}

// The report of a material is current when its report.json records the same command line
// and the same content of the sample file (its size and SHA-256): a file replaced by another
// with an older modification time is compared again. Throws Error, naming the file, for a
// report.json that names another kind of document or a newer version (io/json_schema.h): a
// comparison would replace it.
bool report_current(const fs::path& dir, const Material& m, const std::string& command_line) {
  std::error_code ec;
  const fs::path json = dir / "report.json";
  if (!fs::exists(dir / "report.html", ec) || !fs::exists(json, ec)) return false;
  std::ifstream in(json);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return false;
  }
  const std::string refusal = schema_refusal(j, {kCompareReportSchema}, json.string());
  if (!refusal.empty()) throw Error(refusal + ": it is kept, and this material not compared");
  try {
    if (j.value("command_line", "") != command_line || !j.contains("dataset")) return false;
    const nlohmann::json& d = j["dataset"];
    const std::uintmax_t bytes = fs::file_size(m.path, ec);
    if (ec || d.value("file_bytes", std::uintmax_t{0}) != bytes) return false;
    return d.value("file_sha256", "") == sha256_file_hex(m.path);
  } catch (const nlohmann::json::exception&) {
    return false;
  } catch (const Error&) {
    return false;  // unreadable now: compared again, and its error reported then
  }
}

// A material's name as a folder name inside --out: the file's stem with '/' and control
// characters replaced and no leading dot (so no "..", "." or hidden name); "material" if
// nothing is left.
std::string safe_name(const std::string& stem) {
  std::string name;
  for (char c : stem) {
    const unsigned char u = static_cast<unsigned char>(c);
    name += (c == '/' || u < 0x20 || u == 0x7f) ? '_' : c;
  }
  for (char& c : name) {
    if (c != '.') break;
    c = '_';
  }
  return name.empty() ? std::string("material") : name;
}

// Refuses, before any work, a batch that would write over one of its inputs: the index and
// summary in --out, or a file a material's report owns in DIR/<name>/ (by device and inode).
void refuse_outputs_over_inputs(const std::vector<Material>& materials,
                                const std::vector<std::string>& lists, const fs::path& out_dir) {
  std::vector<std::string> inputs = lists;
  for (const Material& m : materials) inputs.push_back(m.path);
  std::map<std::pair<dev_t, ino_t>, std::string> by_inode;
  for (const std::string& in : inputs) {
    struct stat st {};
    if (::stat(in.c_str(), &st) == 0) by_inode.emplace(std::make_pair(st.st_dev, st.st_ino), in);
  }
  auto check = [&](const fs::path& out) {
    struct stat st {};
    if (::stat(out.c_str(), &st) != 0) return;
    const auto it = by_inode.find({st.st_dev, st.st_ino});
    if (it == by_inode.end()) return;
    throw Error("the input '" + it->second + "' is '" + out.string() +
                "', which the batch writes: refusing to overwrite an input (move it out of '" +
                out_dir.string() + "', or choose another --out)");
  };
  check(out_dir / "index.html");
  check(out_dir / "summary.csv");
  check(out_dir / "summary.json");
  for (const Material& m : materials) {
    for (const std::string& name : report_owned_names((out_dir / m.name).string())) {
      check(out_dir / m.name / name);
    }
  }
}

std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

struct Row {
  Material material;
  bool reported = false;  // its report.json was read
  std::string selected, reason, params, parting, error;
  std::size_t samples = 0;
  std::string thumbnail;  // a data: URI, or empty
};

// The scene's render under the model the scene needs, cut from the report's linear EXR (its
// cells are square, side by side in the order of report.json's scene candidates) and tone
// mapped with the report's white point. Empty when the report has no such render.
std::string thumbnail_uri(const fs::path& dir, const nlohmann::json& j) {
  if (!j.contains("scene") || !j["scene"].is_object()) return "";
  const nlohmann::json& s = j["scene"];
  const std::string kind = s.value("kind", ""), chosen = s.value("selected_label", "");
  const double white = s.value("white_point", 0.0);
  if (kind.empty() || !(white > 0.0) || !s.contains("candidates")) return "";
  int cell = -1, i = 0;
  for (const nlohmann::json& c : s["candidates"]) {
    if (c.value("label", "") == chosen) cell = i;
    ++i;
  }
  std::error_code ec;
  const fs::path exr = dir / (kind + ".exr");
  if (cell < 0 || !fs::is_regular_file(exr, ec)) return "";
  try {
    const RgbImage all = read_exr(exr.string());
    const int side = all.height;
    if (side <= 0 || (cell + 1) * side > all.width) return "";
    RgbImage one(side, side);
    for (int y = 0; y < side; ++y) std::copy_n(all.at(cell * side, y), 3 * side, one.at(0, y));
    return "data:image/png;base64," +
           base64_encode(encode_png(tone_map(one, ToneMap{1.0 / white, ToneCurve::kClamp})));
  } catch (const Error&) {
    return "";  // a damaged render costs the thumbnail, not the index
  }
}

Row read_row(const fs::path& out_dir, const Material& m, const std::string& error) {
  Row r;
  r.material = m;
  r.error = error;
  const fs::path dir = out_dir / m.name;
  std::ifstream in(dir / "report.json");
  if (!in) {
    if (r.error.empty()) r.error = "no report (not compared yet?)";
    return r;
  }
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    const std::string refusal =
        schema_refusal(j, {kCompareReportSchema}, (dir / "report.json").string());
    if (!refusal.empty()) {
      if (r.error.empty()) r.error = refusal;
      return r;
    }
    r.reported = true;
    r.selected = j.value("selected_label", "");
    r.reason = j.value("reason", "");
    const auto summary = j.value("summary", std::vector<std::string>{});
    if (summary.size() > 1) r.params = summary[1];
    if (summary.size() > 2) r.parting = summary[2];
    if (j.contains("dataset")) r.samples = j["dataset"].value("n_samples", std::size_t{0});
    r.thumbnail = thumbnail_uri(dir, j);
  } catch (const nlohmann::json::exception& e) {
    r.reported = false;
    r.error = std::string("unreadable report.json: ") + e.what();
  }
  return r;
}

// summary.json: the rows of summary.csv, with null for what a material's report does not
// give (docs/schemas/batch-summary.schema.json).
nlohmann::ordered_json summary_json(const std::vector<Row>& rows) {
  auto text = [](const std::string& s) {
    return s.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(s);
  };
  nlohmann::ordered_json materials = nlohmann::ordered_json::array();
  for (const Row& r : rows) {
    nlohmann::ordered_json m = nlohmann::ordered_json::object();
    m["name"] = r.material.name;
    m["file"] = r.material.path;
    m["selected"] = r.reported ? text(r.selected) : nullptr;
    m["samples"] = r.reported ? nlohmann::ordered_json(r.samples) : nullptr;
    m["key_parameters"] = r.reported ? text(r.params) : nullptr;
    m["where_models_part"] = r.reported ? text(r.parting) : nullptr;
    m["error"] = text(r.error);
    materials.push_back(m);
  }
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  j["materials"] = materials;
  return with_schema(kBatchSummarySchema, j);
}

void write_index(const fs::path& out_dir, const std::vector<Row>& rows) {
  write_file_atomically((out_dir / "summary.csv").string(), [&](std::ostream& os) {
    os << "name,file,selected,samples,key_parameters,where_models_part,error\n";
    for (const Row& r : rows) {
      os << csv_cell(r.material.name) << "," << csv_cell(r.material.path) << ","
         << csv_cell(r.selected) << "," << r.samples << "," << csv_cell(r.params) << ","
         << csv_cell(r.parting) << "," << csv_cell(r.error) << "\n";
    }
  });
  const std::string summary = summary_json(rows).dump(2) + "\n";
  write_file_atomically((out_dir / "summary.json").string(),
                        [&](std::ostream& os) { os << summary; });
  write_file_atomically((out_dir / "index.html").string(), [&](std::ostream& h) {
    h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>anisofit: " << rows.size()
      << " materials</title>\n<style>body{font-family:sans-serif}"
      << "td,th{border-bottom:1px solid #ccc;padding:4px 8px;vertical-align:top;text-align:left}"
      << ".err{color:#a00}</style></head><body>\n<h1>Model comparison of " << rows.size()
      << " materials</h1>\n<table>\n<tr><th>material</th><th>render</th><th>selected model</th>"
      << "<th>key parameters</th><th>where the models part</th></tr>\n";
    for (const Row& r : rows) {
      const std::string name = html_escape(r.material.name);
      h << "<tr><td><a href=\"" << name << "/report.html\">" << name << "</a><br><small>"
        << html_escape(r.material.path) << "<br>" << r.samples << " samples</small></td><td>";
      if (!r.thumbnail.empty())
        h << "<img src=\"" << r.thumbnail << "\" width=\"160\" alt=\"the scene under "
          << html_escape(r.selected) << "\">";
      h << "</td>";
      if (!r.error.empty()) {
        h << "<td colspan=\"3\" class=\"err\">" << html_escape(r.error) << "</td></tr>\n";
        continue;
      }
      h << "<td><b>" << html_escape(r.selected) << "</b><br><small>" << html_escape(r.reason)
        << "</small></td><td>" << html_escape(r.params) << "</td><td>" << html_escape(r.parting)
        << "</td></tr>\n";
    }
    h << "</table>\n</body></html>\n";
  });
}

}  // namespace

std::vector<Material> batch_materials(const std::vector<std::string>& inputs,
                                      std::vector<std::string>* notes) {
  std::vector<fs::path> files;
  for (const std::string& in : inputs) {
    std::error_code ec;
    const fs::path p(in);
    if (fs::is_directory(p, ec)) {
      std::vector<fs::path> found;
      for (const auto& e : fs::directory_iterator(p)) {
        if (e.is_regular_file() && has_sample_extension(e.path())) found.push_back(e.path());
      }
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else if (p.extension() == ".list") {
      const std::vector<fs::path> listed = read_batch_list(p.string());
      files.insert(files.end(), listed.begin(), listed.end());
    } else {
      files.push_back(p);
    }
  }
  if (files.empty()) throw Error("no sample files in " + inputs.front());
  std::vector<Material> out;
  // The batch's own files in --out are not material names.
  std::set<std::string> taken = {"index.html", "summary.csv", "summary.json"};
  for (const fs::path& f : files) {
    std::error_code ec;
    if (!fs::is_regular_file(f, ec)) throw Error("cannot read '" + f.string() + "'");
    const std::string wanted = safe_name(f.stem().string());
    std::string name = wanted;
    for (int k = 2; taken.count(name); ++k) name = wanted + "-" + std::to_string(k);
    taken.insert(name);
    if (notes != nullptr && name != f.stem().string()) {
      notes->push_back(
          "the report of '" + f.string() + "' is in DIR/" + name +
          (wanted == f.stem().string()
               ? " (another material is named '" + wanted + "')"
               : " (its name '" + f.stem().string() + "' is not a plain folder name)"));
    }
    out.push_back({name, f.string()});
  }
  return out;
}

int run_batch(const BatchRequest& request, const ComparisonProgress& progress) {
  if (request.task_count < 1 || request.task_index < 0 ||
      request.task_index >= request.task_count) {
    throw Error("--task-index must be in [0, --task-count), got " +
                std::to_string(request.task_index) + " of " + std::to_string(request.task_count));
  }
  if (request.jobs < 1) throw Error("--jobs must be at least 1");
  std::vector<std::string> notes;
  const std::vector<Material> materials = batch_materials(request.inputs, &notes);
  const fs::path out_dir(request.out_dir);
  std::vector<std::string> lists;
  for (const std::string& in : request.inputs) {
    if (fs::path(in).extension() == ".list") lists.push_back(in);
  }
  refuse_outputs_over_inputs(materials, lists, out_dir);
  ensure_directory(out_dir.string());
  std::vector<std::string> errors(materials.size());
  std::mutex print;
  auto say = [&](const std::string& line) {
    std::lock_guard<std::mutex> lock(print);
    if (progress.line) progress.line(line);
  };
  auto tell = [&](const std::string& line) {
    std::lock_guard<std::mutex> lock(print);
    if (progress.notice) progress.notice(line);
  };
  for (const std::string& n : notes) tell(n);
  if (!request.merge_only) {
    std::vector<std::size_t> mine;
    for (std::size_t i = 0; i < materials.size(); ++i) {
      if (static_cast<int>(i % request.task_count) == request.task_index) mine.push_back(i);
    }
    auto one = [&](int k) {
      const Material& m = materials[mine[k]];
      ComparisonRequest r = request.base;
      r.data_path = m.path;
      r.out_dir = (out_dir / m.name).string();
      r.report.command_line =
          "anisofit compare " + m.path + " --out " + r.out_dir + request.options_text;
      try {
        if (report_current(r.out_dir, m, r.report.command_line)) {
          say(m.name + ": skipped, its report is complete and current");
          return;
        }
        say(m.name + ": comparing " + m.path + "...");
        // Several materials at once share standard error: lines only, each with its name.
        ComparisonProgress p;
        if (progress.line) p.line = [&](const std::string& line) { say(m.name + ": " + line); };
        p.notice = [&](const std::string& line) { tell(m.name + ": " + line); };
        const ComparisonOutcome o = run_comparison(r, p);
        say(m.name + ": " + (o.summary.empty() ? std::string() : o.summary[0]));
      } catch (const Error& e) {
        errors[mine[k]] = e.what();
        tell(m.name + ": error: " + e.what());
      }
    };
    // One material at a time keeps the fitter's own threads; several at once run each
    // material's fits on one thread (parallel_for runs nested calls serially).
    if (request.jobs == 1) {
      for (std::size_t k = 0; k < mine.size(); ++k) one(static_cast<int>(k));
    } else {
      parallel_for(static_cast<int>(mine.size()), request.jobs, one);
    }
  }
  int failed = 0;
  for (const std::string& e : errors) failed += !e.empty();
  if (request.task_count > 1 && !request.merge_only) return failed;  // the merge writes the index
  std::vector<Row> rows;
  for (std::size_t i = 0; i < materials.size(); ++i) {
    rows.push_back(read_row(out_dir, materials[i], errors[i]));
    if (request.merge_only && !rows.back().error.empty()) ++failed;
  }
  write_index(out_dir, rows);
  say("wrote " + (out_dir / "index.html").string() + ", summary.csv and summary.json (" +
      std::to_string(materials.size()) + " materials, " + std::to_string(failed) + " failed)");
  return failed;
}

}  // namespace anisofit::app
