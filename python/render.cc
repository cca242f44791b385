// anisofit.render: render/render.h's brushed cylinder, disk or sphere as a float32 image.
#include "render/render.h"

#include <pybind11/stl.h>

#include "python/common.h"

namespace anisofit::python {
namespace {

using namespace pybind11::literals;

std::pair<double, double> angle_pair(const py::object& value, const char* name) {
  try {
    const auto v = py::cast<std::vector<double>>(value);
    if (v.size() == 2) return {v[0], v[1]};
  } catch (const py::cast_error&) {
  }
  throw Error(std::string(name) + ": expected (theta, phi) in degrees, got " +
              std::string(py::str(py::repr(value))));
}

py::array_t<float> render_image(const std::string& model, const py::object& params,
                                const std::string& scene, const py::object& light,
                                const py::object& view, const py::object& size, int samples,
                                double height, const py::object& background) {
  const ModelParams p = params_from_mapping(lobe_from_name(model), params);
  Scene s;
  s.kind = scene_from_name(scene);
  s.height = height;
  const auto [light_theta, light_phi] = angle_pair(light, "light");
  const auto [view_theta, view_phi] = angle_pair(view, "view");
  RenderOptions options;
  const auto [w, h] = angle_pair(size, "size");
  options.width = static_cast<int>(w);
  options.height = static_cast<int>(h);
  if (options.width != w || options.height != h) {
    throw Error("size: expected (width, height) in whole pixels");
  }
  options.samples = samples;
  const auto bg = py::cast<std::vector<double>>(
      py::isinstance<py::sequence>(background) ? background : py::make_tuple(background));
  if (bg.size() != 1 && bg.size() != 3) {
    throw Error("background: expected one value or (r, g, b), linear");
  }
  for (int ch = 0; ch < 3; ++ch) {
    options.background[ch] = static_cast<float>(bg.size() == 1 ? bg[0] : bg[ch]);
  }
  Render r = without_gil([&] {
    return render(p, s, world_direction(light_theta, light_phi),
                  world_direction(view_theta, view_phi), options);
  });
  return owning_array(std::move(r.image.pixels), {r.image.height, r.image.width, 3});
}

}  // namespace

void bind_render(py::module_& m) {
  m.def("render", &render_image, "model"_a, "params"_a = py::none(), py::kw_only(),
        "scene"_a = "cylinder", "light"_a = py::make_tuple(60.0, 0.0),
        "view"_a = py::make_tuple(50.0, 90.0), "size"_a = py::make_tuple(256, 256), "samples"_a = 1,
        "height"_a = 1.0, "background"_a = 0.0,
        R"(Renders a brushed object under a model, as `anisofit render` does.

model, params  as eval(): "takagi" or "ohira" and a dict of parameters.
scene          "cylinder" (top brushed in circles, side around the circumference), "disk" or
               "sphere" (straight brushing).
light, view    distant directions (theta, phi) in degrees in the world frame of
               docs/figures.md: theta from +y (up), phi from +x towards +z.
size           (width, height) in pixels; samples: per pixel along each axis.
height         the cylinder's height (radius 1).  background: linear value or (r, g, b).

Returns a float32 array (height, width, 3) of linear RGB radiance (the model's intensity for
a light of unit intensity). Runs without the GIL.)");
}

}  // namespace anisofit::python
