// anisofit render: renders a brushed cylinder, disk or sphere under model T or O (or both
// side by side), writes linear EXR and optionally a tone-mapped PNG, and for the cylinder and
// disk prints where the highlights are against docs/models.md claim 1.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "app/commands.h"
#include "app/options.h"
#include "brdf/params.h"
#include "core/error.h"
#include "core/format.h"
#include "core/parse.h"
#include "io/json_schema.h"
#include "render/highlight.h"
#include "render/image_io.h"
#include "render/render.h"

namespace anisofit::app {
namespace {

struct RenderArgs {
  std::string model;
  std::vector<std::string> params;
  std::string scene = "cylinder";
  double height = 1.0;
  std::vector<double> light;  // THETA, PHI
  std::vector<double> view;
  std::vector<int> size = {256, 256};
  int samples = 1;
  std::string out;
  std::string png;
  double exposure = 1.0;
  std::string tone = "clamp";
  std::vector<double> background = {0.0};
  std::string vary;
  std::optional<double> specular_peak;
  bool captions = false;
  bool mark_alpha = false;
  bool json = false;
  bool force = false;
};

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string::size_type start = 0;
  while (true) {
    const auto end = text.find(separator, start);
    parts.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return parts;
}

// The whole text as a finite number (core/parse.h).
bool parse_into(const std::string& text, double* value) {
  const std::optional<double> v = parse_finite(text);
  if (v) *value = *v;
  return v.has_value();
}

bool has_extension(const std::string& path, const std::string& ext) {
  if (path.size() < ext.size()) return false;
  std::string tail = path.substr(path.size() - ext.size());
  std::transform(tail.begin(), tail.end(), tail.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return tail == ext;
}

std::string short_number(double v) {
  std::ostringstream os;
  os.precision(4);
  os << v;
  return os.str();
}

// "MODEL:NAME=VALUE" applies to one model only; "NAME=VALUE" to every model that has NAME.
struct Assignment {
  std::optional<Lobe> lobe;
  std::string name;
  std::string text;  // "NAME=VALUE", as params_from_assignments takes it
};

Assignment parse_assignment(const std::string& item) {
  Assignment a;
  a.text = item;
  const auto eq = item.find('=');
  const auto colon = item.find(':');
  if (colon != std::string::npos && (eq == std::string::npos || colon < eq)) {
    a.lobe = lobe_from_name(item.substr(0, colon));
    a.text = item.substr(colon + 1);
  }
  a.name = a.text.substr(0, a.text.find('='));
  return a;
}

// One rendered cell: a model with its parameters and a caption.
struct Cell {
  ModelParams params;
  std::string caption;
  std::string varied;  // "name=value" or empty
};

std::vector<Lobe> parse_models(const std::string& text) {
  std::vector<Lobe> lobes;
  for (const std::string& name : split(text, ',')) {
    const Lobe lobe = lobe_from_name(name);
    if (std::find(lobes.begin(), lobes.end(), lobe) != lobes.end()) {
      throw Error("--model: '" + name + "' given twice");
    }
    lobes.push_back(lobe);
  }
  return lobes;
}

std::vector<Cell> make_cells(const RenderArgs& args) {
  const std::vector<Lobe> lobes = parse_models(args.model);
  // Each assignment goes to every selected model that has a parameter of that name, or to
  // the one model it names.
  std::vector<Assignment> assignments;
  for (const std::string& item : args.params) {
    const Assignment a = parse_assignment(item);
    if (a.lobe && std::find(lobes.begin(), lobes.end(), *a.lobe) == lobes.end()) {
      throw Error("--param '" + item + "': model " + std::string(lobe_name(*a.lobe)) +
                  " is not selected by --model " + args.model);
    }
    if (std::none_of(lobes.begin(), lobes.end(), [&](Lobe l) {
          return (!a.lobe || *a.lobe == l) && find_param(l, a.name) != nullptr;
        })) {
      throw Error("--param '" + item + "': no parameter '" + a.name + "' in model " +
                  (a.lobe ? std::string(lobe_name(*a.lobe)) : args.model));
    }
    assignments.push_back(a);
  }
  std::string vary_name;
  std::vector<double> vary_values;
  if (!args.vary.empty()) {
    const auto eq = args.vary.find('=');
    if (eq == std::string::npos)
      throw Error("--vary: expected NAME=V1,V2,..., got '" + args.vary + "'");
    vary_name = args.vary.substr(0, eq);
    for (const std::string& v : split(args.vary.substr(eq + 1), ',')) {
      double value = 0.0;
      if (!parse_into(v, &value)) throw Error("--vary: '" + v + "' is not a number");
      vary_values.push_back(value);
    }
  }
  std::vector<Cell> cells;
  for (const Lobe lobe : lobes) {
    std::vector<std::string> own;
    for (const Assignment& a : assignments) {
      if ((!a.lobe || *a.lobe == lobe) && find_param(lobe, a.name) != nullptr) {
        own.push_back(a.text);
      }
    }
    const ModelParams base = params_from_assignments(lobe, own);
    if (!vary_name.empty() && find_param(lobe, vary_name) == nullptr) {
      throw Error("--vary: model " + std::string(lobe_name(lobe)) + " has no parameter '" +
                  vary_name + "'");
    }
    const std::vector<double> values = vary_name.empty() ? std::vector<double>{0.0} : vary_values;
    for (const double value : values) {
      Cell cell;
      cell.params = base;
      if (!vary_name.empty()) {
        for (int ch = 0; ch < kMaxChannels; ++ch) cell.params.set(vary_name, ch, value);
        cell.varied = vary_name + "=" + short_number(value);
      }
      if (args.specular_peak) cell.params = with_specular_peak(cell.params, *args.specular_peak);
      validate(cell.params);
      const std::vector<ParamSpec>& table = param_table(lobe);
      std::string caption = lobes.size() > 1 ? std::string(lobe_name(lobe)) + ": " : "";
      for (int k = 0; k < 3; ++k) {
        caption += (k ? " " : "") + std::string(table[k].name) + "=" +
                   short_number(cell.params.get(table[k].name));
      }
      if (!vary_name.empty() && find_param(lobe, vary_name)->full_index > kIndexS3) {
        caption += " " + cell.varied;
      }
      cell.caption = caption;
      cells.push_back(cell);
    }
  }
  return cells;
}

nlohmann::json params_json(const ModelParams& p) {
  nlohmann::json j = nlohmann::json::object();
  for (const ParamSpec& spec : param_table(p.lobe)) {
    if (spec.per_channel && p.channels == 3) {
      j[std::string(spec.name)] = {p.get(spec.name, 0), p.get(spec.name, 1), p.get(spec.name, 2)};
    } else {
      j[std::string(spec.name)] = p.get(spec.name, 0);
    }
  }
  return j;
}

void run_render(const RenderArgs& args) {
  const double light_theta = args.light[0], light_phi = args.light[1];
  const double view_theta = args.view[0], view_phi = args.view[1];
  // THETA, PHI in degrees (CLI11 has split and checked the numbers).
  const Vec3<double> light = user_world_direction("--light", light_theta, light_phi);
  const Vec3<double> view = user_world_direction("--view", view_theta, view_phi);
  RenderOptions options;
  options.width = args.size[0];
  options.height = args.size[1];
  options.samples = args.samples;
  options.background = user_background("--background", args.background);
  const ToneMap tone{args.exposure, tone_curve_from_name(args.tone)};
  Scene scene;
  scene.kind = scene_from_name(args.scene);
  scene.height = args.height;
  if (!has_extension(args.out, ".exr"))
    throw Error("--out must name an .exr file, got '" + args.out + "'");
  if (!args.png.empty() && !has_extension(args.png, ".png")) {
    throw Error("--png must name a .png file, got '" + args.png + "'");
  }
  check_outputs({{"--out", args.out}, {"--png", args.png}}, {});
  const std::vector<Cell> cells = make_cells(args);
  if (cells.size() > 64 || cells.size() * static_cast<size_t>(options.width) > 65536) {
    throw Error("too many images side by side (" + std::to_string(cells.size()) + " of width " +
                std::to_string(options.width) + "): at most 64 and 65536 pixels in all");
  }
  if (!args.force) {
    try {
      check_render_work(static_cast<int>(cells.size()), options);
    } catch (const Error& e) {
      throw Error(std::string(e.what()) + "; use a smaller --size or --samples, or --force");
    }
  }
  for (const Cell& cell : cells) {
    for (const std::string& w : domain_warnings(cell.params)) {
      std::cerr << "anisofit: warning: " << lobe_name(cell.params.lobe) << ": " << w << "\n";
    }
  }

  // Both outputs are claimed (directories checked) before any work, and committed together.
  AtomicPath exr_out(args.out);
  std::unique_ptr<AtomicPath> png_out;
  if (!args.png.empty()) png_out = std::make_unique<AtomicPath>(args.png);

  std::vector<RgbImage> images;
  nlohmann::json cells_json = nlohmann::json::array();
  std::ostringstream text;
  const bool measure = scene.kind != SceneKind::kSphere;
  if (args.mark_alpha && !measure) throw Error("--mark-alpha needs the cylinder or disk scene");
  std::vector<std::vector<RimMark>> marks;
  for (const Cell& cell : cells) {
    const Render r = render(cell.params, scene, light, view, options);
    nlohmann::json cj = {{"model", std::string(lobe_name(cell.params.lobe))},
                         {"caption", cell.caption},
                         {"params", params_json(cell.params)}};
    if (measure) {
      const CylinderHighlights h = measure_cylinder_highlights(r);
      cj["highlights"] = highlights_to_json(h);
      text << "[" << cell.caption << "]\n" << format_highlights(h) << "\n";
      marks.push_back(alpha_marks(r, h));
    }
    cells_json.push_back(cj);
    images.push_back(r.image);
  }
  const RgbImage image = hstack(images, options.background[0]);
  require_finite_pixels(image);  // before anything is written
  write_exr_uncommitted(exr_out, image);
  if (png_out) {
    cv::Mat png = tone_map(image, tone);
    if (args.mark_alpha) {
      for (size_t i = 0; i < marks.size(); ++i) {
        draw_marks(png, static_cast<int>(i) * options.width, marks[i]);
      }
    }
    if (args.captions) {
      std::vector<std::string> captions;
      for (const Cell& cell : cells) captions.push_back(cell.caption);
      png = add_captions(png, options.width, captions);
    }
    write_png_uncommitted(*png_out, png);
  }
  exr_out.commit();
  if (png_out) png_out->commit();
  std::cerr << "anisofit: wrote " << args.out << " (" << image.width << "x" << image.height
            << ", linear RGB)" << (args.png.empty() ? "" : " and " + args.png) << "\n";

  if (args.json) {
    nlohmann::json j = {{"scene", args.scene},
                        {"light",
                         {{"theta_deg", light_theta},
                          {"phi_deg", light_phi},
                          {"world", {light.x(), light.y(), light.z()}}}},
                        {"view",
                         {{"theta_deg", view_theta},
                          {"phi_deg", view_phi},
                          {"world", {view.x(), view.y(), view.z()}}}},
                        {"cell_size", {options.width, options.height}},
                        {"image_size", {image.width, image.height}},
                        {"exr", args.out},
                        {"png", args.png.empty() ? nlohmann::json() : nlohmann::json(args.png)},
                        {"cells", cells_json}};
    std::cout << with_schema(kRenderSchema, j).dump(2) << "\n";
  } else {
    std::cout << text.str();
  }
}

}  // namespace

void register_render(CLI::App& root) {
  auto args = std::make_shared<RenderArgs>();
  auto* cmd = root.add_subcommand(
      "render",
      "Render a brushed cylinder, disk or sphere under a model (linear EXR, optional PNG). "
      "World frame: y up; directions THETA,PHI in degrees, THETA from +y, PHI from +x towards "
      "+z. For the cylinder and disk, prints where the highlights are against docs/models.md claim "
      "1.");
  cmd->add_option("--model", args->model, "takagi, ohira, or takagi,ohira (side by side)")
      ->required();
  cmd->add_option("--param", args->params,
                  "NAME=VALUE (repeatable); ks, kd, ka take 1 or 3 (r,g,b) values; a name "
                  "applies to every selected model that has it, MODEL:NAME=VALUE to one model");
  cmd->add_option("--scene", args->scene, "cylinder, sphere or disk")->capture_default_str();
  cmd->add_option("--height", args->height, "cylinder height (radius 1)")
      ->check(kFiniteNumber)
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--light", args->light, "direction towards the light, THETA,PHI (deg)")
      ->delimiter(',')
      ->expected(2)
      ->check(kFiniteNumber)
      ->required();
  cmd->add_option("--view", args->view, "direction towards the eye, THETA,PHI (deg)")
      ->delimiter(',')
      ->expected(2)
      ->check(kFiniteNumber)
      ->required();
  cmd->add_option("--size", args->size, "WIDTHxHEIGHT of each image, pixels (1 to 16384 each)")
      ->delimiter('x')
      ->expected(2)
      ->check(kWholeNumber)
      ->check(CLI::Range(1, 16384))
      ->default_str("256x256");
  cmd->add_option("--samples", args->samples, "samples per pixel along each axis (N x N)")
      ->check(kWholeNumber)
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->add_option("--out", args->out, "output .exr (linear RGB, 32-bit float)")->required();
  cmd->add_option("--png", args->png, "also write a tone-mapped sRGB .png");
  cmd->add_option("--exposure", args->exposure, "PNG: linear multiplier before clamping to [0,1]")
      ->check(kFiniteNumber)
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--tone", args->tone, "PNG tone curve after exposure: clamp or reinhard")
      ->capture_default_str();
  cmd->add_option("--background", args->background, "linear background, V or R,G,B (0 to 1e30)")
      ->delimiter(',')
      ->expected(1, 3)
      ->check(kFiniteNumber)
      ->check(CLI::Range(0.0, kMaxBackground))
      ->default_str("0");
  cmd->add_option("--vary", args->vary,
                  "NAME=V1,V2,...: one image per value, side by side (psi in degrees)");
  cmd->add_option("--specular-peak", args->specular_peak,
                  "set ks so that the lobe's peak 2 ks c (2 ks r) equals this value");
  cmd->add_flag("--captions", args->captions, "PNG: caption each image with its parameters");
  cmd->add_flag("--mark-alpha", args->mark_alpha,
                "PNG: mark the rim points at theta = alpha and alpha + 180 (claim 1)");
  cmd->add_flag("--json", args->json, "print the result as JSON on stdout");
  cmd->add_flag("--force", args->force,
                "render even past the work limits (2e9 ray samples, 4 GiB of images)");
  cmd->callback([args] { run_render(*args); });
}

}  // namespace anisofit::app
