#include "render/render.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "brdf/model.h"
#include "brdf/params.h"
#include "core/error.h"
#include "core/format.h"
#include "core/interrupt.h"
#include "core/memory.h"

namespace anisofit {
namespace {

constexpr int kMaxSize = 16384;
// RenderOptions::interrupted is asked once per this many ray samples (about a millisecond).
constexpr std::uint64_t kRaySamplesPerAsk = 8192;
constexpr double kViewMargin = 1.06;
// Below this |x - (x.n) n| the straight-brushing direction of the sphere is undefined.
constexpr double kSpherePole = 1e-9;

Vec3<double> unit_or_throw(const Vec3<double>& d, const char* what) {
  const double n = d.norm();
  if (!std::isfinite(n) || n <= 0.0)
    throw Error(std::string(what) + " direction is zero or not finite");
  return d / n;
}

// Local values of L and V in the brushing frame, then the model.
struct PointShade {
  std::array<double, 3> rgb{0.0, 0.0, 0.0};
  double lobe = 0.0;
};

// L and V of a hit in its brushing frame (x = u, y = v, z = w).
void local_directions(const SurfaceHit& hit, const Vec3<double>& light, const Vec3<double>& view,
                      Vec3<double>* l, Vec3<double>* v) {
  *l = Vec3<double>(light.dot(hit.u), light.dot(hit.v), light.dot(hit.w));
  *v = Vec3<double>(view.dot(hit.u), view.dot(hit.v), view.dot(hit.w));
}

// A model's shading at local L and V.
struct ModelShader {
  const ModelParams& params;
  std::vector<double> x = params.full_vector();
  double cos_psi = std::cos(params.psi), sin_psi = std::sin(params.psi);

  PointShade operator()(const Vec3<double>& l, const Vec3<double>& v) const {
    PointShade out;
    const int channels = params.channels;
    if (!(l.z() > 0.0) || !(v.z() > 0.0)) {
      // Unlit or unseen: the direct terms vanish, the ambient term stays.
      for (int ch = 0; ch < 3; ++ch) out.rgb[ch] = params.ka[channels == 1 ? 0 : ch];
      return out;
    }
    double value[kMaxChannels] = {0.0, 0.0, 0.0};
    model_intensity(params.lobe, channels, x.data(), l, v, value);
    for (int ch = 0; ch < 3; ++ch) out.rgb[ch] = value[channels == 1 ? 0 : ch];
    out.lobe = lobe_value(params.lobe, l, v, half_vector(l, v), params.s1, params.s2, params.s3,
                          cos_psi, sin_psi);
    return out;
  }
};

// A renderer's material at local L and V: its BRDF times cos theta_i, the GGX term (ks-free)
// as the lobe; nothing where either direction is below the surface (no ambient term).
struct MaterialShader {
  const MicrofacetMaterial& m;

  PointShade operator()(const Vec3<double>& l, const Vec3<double>& v) const {
    PointShade out;
    if (!(l.z() > 0.0) || !(v.z() > 0.0)) return out;
    const std::array<double, kMaxChannels> f = microfacet_brdf(m, l, v);
    for (int ch = 0; ch < 3; ++ch) out.rgb[ch] = f[m.channels == 1 ? 0 : ch] * l.z();
    out.lobe =
        ggx_specular(l, v, m.alpha_u, m.alpha_v, std::cos(m.psi), std::sin(m.psi), m.masking) *
        l.z();
    return out;
  }
};

// Points whose projection bounds the object's outline.
std::vector<Vec3<double>> outline_points(const Scene& scene, const Camera& camera) {
  std::vector<Vec3<double>> points;
  if (scene.kind == SceneKind::kSphere) {
    for (const Vec3<double>& d :
         {camera.right, Vec3<double>(-camera.right), camera.up, Vec3<double>(-camera.up)}) {
      points.push_back(d);
    }
    return points;
  }
  constexpr int kSteps = 720;
  for (int i = 0; i < kSteps; ++i) {
    const double t = 2.0 * kPi * i / kSteps;
    points.emplace_back(std::cos(t), 0.0, std::sin(t));
    if (scene.kind == SceneKind::kCylinder) {
      points.emplace_back(std::cos(t), -scene.height, std::sin(t));
    }
  }
  return points;
}

}  // namespace

namespace {

// Sine and cosine of an angle in degrees, exact at multiples of 90 degrees (so that a light
// given as 180,0 is exactly (0, -1, 0) and not 1e-16 above a vertical face).
void sin_cos_degrees(double degrees, double* s, double* c) {
  const double reduced = std::remainder(degrees, 360.0);  // [-180, 180]
  if (reduced == 0.0)
    *s = 0.0, *c = 1.0;
  else if (reduced == 90.0)
    *s = 1.0, *c = 0.0;
  else if (reduced == -90.0)
    *s = -1.0, *c = 0.0;
  else if (reduced == 180.0 || reduced == -180.0)
    *s = 0.0, *c = -1.0;
  else
    *s = std::sin(reduced * kDegToRad), *c = std::cos(reduced * kDegToRad);
}

}  // namespace

Vec3<double> world_direction(double theta_deg, double phi_deg) {
  double st, ct, sp, cp;
  sin_cos_degrees(theta_deg, &st, &ct);
  sin_cos_degrees(phi_deg, &sp, &cp);
  return {st * cp, ct, st * sp};
}

Vec3<double> user_world_direction(std::string_view what, double theta_deg, double phi_deg) {
  if (!(theta_deg >= 0.0 && theta_deg <= 180.0)) {
    throw Error(std::string(what) +
                ": theta is measured from the +y axis and must be in [0, 180] degrees, got " +
                format_exact(theta_deg));
  }
  if (!std::isfinite(phi_deg)) {
    throw Error(std::string(what) + ": phi must be finite, got " + format_exact(phi_deg));
  }
  return world_direction(theta_deg, phi_deg);
}

std::array<float, 3> user_background(std::string_view what, const std::vector<double>& values) {
  if (values.size() != 1 && values.size() != 3) {
    throw Error(std::string(what) + ": expected one value or three (r, g, b), got " +
                std::to_string(values.size()));
  }
  std::array<float, 3> out{};
  for (int ch = 0; ch < 3; ++ch) {
    const double v = values[values.size() == 1 ? 0 : ch];
    if (!(v >= 0.0 && v <= kMaxBackground)) {
      throw Error(std::string(what) + ": a linear value in [0, " + format_sig(kMaxBackground, 3) +
                  "], got " + format_exact(v));
    }
    out[ch] = static_cast<float>(v);
  }
  return out;
}

void check_render_work(int images, const RenderOptions& options) {
  const double pixels = static_cast<double>(images) * options.width * options.height;
  const double ray_samples = pixels * options.samples * options.samples;
  const double image_bytes = pixels * (3 * sizeof(float) * 2 + 3);
  if (ray_samples <= kMaxRaySamples && image_bytes <= kMaxImageBytes) return;
  constexpr double kGiB = 1024.0 * 1024 * 1024;
  throw Error("this render asks for " + format_sig(ray_samples, 3) + " ray samples and " +
              format_sig(image_bytes / kGiB, 3) +
              " GiB of images (limits: " + format_sig(kMaxRaySamples, 3) + " samples, " +
              format_sig(kMaxImageBytes / kGiB, 3) + " GiB)");
}

void require_finite_pixels(const RgbImage& image) {
  const std::size_t non_finite = static_cast<std::size_t>(std::count_if(
      image.pixels.begin(), image.pixels.end(), [](float v) { return !std::isfinite(v); }));
  if (non_finite > 0) {
    throw Error(std::to_string(non_finite) +
                " pixel values are not finite numbers (the model overflows a 32-bit float at "
                "these parameters): scale ks, kd or the lobe down");
  }
}

std::string_view scene_name(SceneKind kind) {
  switch (kind) {
    case SceneKind::kCylinder:
      return "cylinder";
    case SceneKind::kSphere:
      return "sphere";
    case SceneKind::kDisk:
      return "disk";
  }
  return "cylinder";
}

SceneKind scene_from_name(std::string_view name) {
  if (name == "cylinder") return SceneKind::kCylinder;
  if (name == "sphere") return SceneKind::kSphere;
  if (name == "disk") return SceneKind::kDisk;
  throw Error("unknown scene '" + std::string(name) + "' (expected cylinder, sphere or disk)");
}

std::string_view face_name(Face face) {
  switch (face) {
    case Face::kBackground:
      return "background";
    case Face::kTop:
      return "top";
    case Face::kSide:
      return "side";
    case Face::kBottom:
      return "bottom";
    case Face::kSphere:
      return "sphere";
  }
  return "background";
}

void brushing_frame(Face face, const Vec3<double>& point, Vec3<double>* u, Vec3<double>* v,
                    Vec3<double>* w) {
  if (face == Face::kSphere) {
    *w = point.normalized();
    const Vec3<double> x_axis(1.0, 0.0, 0.0);
    Vec3<double> m = x_axis - x_axis.dot(*w) * (*w);
    const double m_norm = m.norm();
    if (m_norm < kSpherePole) {
      // Pole n = +-x: the world x axis has no tangential part. Any tangent will do for a
      // single point; the world z axis is tangent there.
      m = Vec3<double>(0.0, 0.0, 1.0);
    } else {
      m /= m_norm;
    }
    *u = m;
    *v = w->cross(*u);
    return;
  }
  const double t = std::atan2(point.z(), point.x());
  const double c = std::cos(t), s = std::sin(t);
  *u = Vec3<double>(-s, 0.0, c);
  switch (face) {
    case Face::kTop:
      *w = Vec3<double>(0.0, 1.0, 0.0);
      break;
    case Face::kSide:
      *w = Vec3<double>(c, 0.0, s);
      break;
    default:  // bottom
      *w = Vec3<double>(0.0, -1.0, 0.0);
      break;
  }
  *v = w->cross(*u);  // top: (c, 0, s); side: (0, -1, 0); bottom: (-c, 0, -s)
}

bool intersect(const Scene& scene, const Vec3<double>& origin, const Vec3<double>& direction,
               SurfaceHit* hit) {
  constexpr double kMinT = 1e-9;
  double best_t = std::numeric_limits<double>::infinity();
  Face best_face = Face::kBackground;
  auto consider = [&](Face face, double t) {
    if (t > kMinT && t < best_t) best_t = t, best_face = face;
  };
  auto plane = [&](Face face, double y) {
    if (std::abs(direction.y()) < 1e-15) return;
    const double t = (y - origin.y()) / direction.y();
    const Vec3<double> p = origin + t * direction;
    if (p.x() * p.x() + p.z() * p.z() <= 1.0) consider(face, t);
  };
  switch (scene.kind) {
    case SceneKind::kDisk:
      plane(Face::kTop, 0.0);
      break;
    case SceneKind::kCylinder: {
      plane(Face::kTop, 0.0);
      plane(Face::kBottom, -scene.height);
      // (ox + t dx)^2 + (oz + t dz)^2 = 1
      const double a = direction.x() * direction.x() + direction.z() * direction.z();
      if (a > 1e-15) {
        const double b = origin.x() * direction.x() + origin.z() * direction.z();
        const double c = origin.x() * origin.x() + origin.z() * origin.z() - 1.0;
        const double disc = b * b - a * c;
        if (disc >= 0.0) {
          const double root = std::sqrt(disc);
          for (const double t : {(-b - root) / a, (-b + root) / a}) {
            const double y = origin.y() + t * direction.y();
            if (y <= 0.0 && y >= -scene.height) consider(Face::kSide, t);
          }
        }
      }
      break;
    }
    case SceneKind::kSphere: {
      const double b = origin.dot(direction);
      const double c = origin.squaredNorm() - 1.0;
      const double disc = b * b - c;
      if (disc >= 0.0) {
        const double root = std::sqrt(disc);
        consider(Face::kSphere, -b - root);
        consider(Face::kSphere, -b + root);
      }
      break;
    }
  }
  if (best_face == Face::kBackground) return false;
  hit->face = best_face;
  hit->t = best_t;
  hit->point = origin + best_t * direction;
  if (best_face == Face::kSide) {
    // Put the point exactly on the unit circle so that the frame is exactly orthonormal.
    const double t = std::atan2(hit->point.z(), hit->point.x());
    hit->point.x() = std::cos(t);
    hit->point.z() = std::sin(t);
  }
  hit->theta = std::atan2(hit->point.z(), hit->point.x());
  brushing_frame(best_face, hit->point, &hit->u, &hit->v, &hit->w);
  return true;
}

Vec3<double> Camera::ray_origin(double px, double py) const {
  return centre + (px - 0.5 * width) * pixel_size * right + (0.5 * height - py) * pixel_size * up +
         distance * view;
}

Eigen::Vector2d Camera::project(const Vec3<double>& point) const {
  const Vec3<double> d = point - centre;
  return {d.dot(right) / pixel_size + 0.5 * width, 0.5 * height - d.dot(up) / pixel_size};
}

void check_scene_and_size(const Scene& scene, int width, int height) {
  if (width < 1 || height < 1 || width > kMaxSize || height > kMaxSize) {
    throw Error("image size must be between 1x1 and " + std::to_string(kMaxSize) + "x" +
                std::to_string(kMaxSize) + ", got " + std::to_string(width) + "x" +
                std::to_string(height));
  }
  if (scene.kind == SceneKind::kCylinder && !(scene.height > 0.0 && std::isfinite(scene.height))) {
    throw Error("cylinder height must be > 0 and finite");
  }
}

Camera make_camera(const Scene& scene, const Vec3<double>& view, int width, int height) {
  Camera camera;
  camera.view = view.normalized();
  camera.width = width;
  camera.height = height;
  const Vec3<double> y_axis(0.0, 1.0, 0.0);
  Vec3<double> right = y_axis.cross(camera.view);
  if (right.norm() < 1e-9) right = Vec3<double>(0.0, 0.0, -1.0).cross(camera.view);
  camera.right = right.normalized();
  camera.up = camera.view.cross(camera.right);
  double x_min = std::numeric_limits<double>::infinity(), x_max = -x_min;
  double y_min = x_min, y_max = -x_min;
  for (const Vec3<double>& p : outline_points(scene, camera)) {
    const double x = p.dot(camera.right), y = p.dot(camera.up);
    x_min = std::min(x_min, x), x_max = std::max(x_max, x);
    y_min = std::min(y_min, y), y_max = std::max(y_max, y);
  }
  camera.centre = 0.5 * (x_min + x_max) * camera.right + 0.5 * (y_min + y_max) * camera.up;
  camera.pixel_size = kViewMargin * std::max((x_max - x_min) / width, (y_max - y_min) / height);
  camera.distance = 4.0 + 2.0 * scene.height;
  return camera;
}

namespace {

// A render's image and buffers, sized and cleared, and its scene, directions and camera; the
// checks render() makes of the scene, the size and the sample count.
// What a render and a traced view both hold of their view: render()'s checks of the scene, the
// size and the sample count, the unit directions and the camera.
template <typename View>
void set_view(const Scene& scene, const Vec3<double>& light, const Vec3<double>& view,
              const RenderOptions& options, View* out) {
  check_scene_and_size(scene, options.width, options.height);
  if (options.samples < 1 || options.samples > 64) {
    throw Error("samples per pixel axis must be between 1 and 64, got " +
                std::to_string(options.samples));
  }
  out->scene = scene;
  out->light = unit_or_throw(light, "light");
  out->view = unit_or_throw(view, "view");
  out->camera = make_camera(scene, out->view, options.width, options.height);
}

Render blank_render(const Scene& scene, const Vec3<double>& light, const Vec3<double>& view,
                    const RenderOptions& options) {
  Render out;
  set_view(scene, light, view, options, &out);
  const size_t n = static_cast<size_t>(options.width) * options.height;
  allocate_or_explain(
      static_cast<double>(n) * (3 * sizeof(float) + sizeof(Face) + 2 * sizeof(double)),
      "a " + std::to_string(options.width) + "x" + std::to_string(options.height) +
          " render (its image and per-pixel buffers)",
      [&] {
        // On huge pages where the kernel has them: filling a large render's buffers costs a
        // page fault per 4 KiB otherwise, half a second for 2048 x 2048 on a virtual machine,
        // during which nothing could ask options.interrupted.
        const auto fill = [](auto& v, std::size_t count, auto value) {
          v.reserve(count);
          advise_huge_pages(v.data(), count * sizeof(value));
          v.assign(count, value);
        };
        out.image.width = options.width;
        out.image.height = options.height;
        fill(out.image.pixels, 3 * n, 0.0f);
        fill(out.face, n, Face::kBackground);
        fill(out.theta, n, std::numeric_limits<double>::quiet_NaN());
        fill(out.lobe, n, 0.0);
      });
  return out;
}

// The rays of a render traced as they are asked for: the ray through a pixel's centre, and
// sample (sx, sy) of the pixel's regular s x s grid.
class LiveRays {
 public:
  LiveRays(const Render& r, int samples)
      : scene_(r.scene), camera_(r.camera), light_(r.light), view_(r.view), s_(samples) {}
  RayHit centre(int px, int py) const { return trace(px + 0.5, py + 0.5); }
  RayHit sample(int px, int py, int sx, int sy) const {
    return trace(px + (sx + 0.5) / s_, py + (sy + 0.5) / s_);
  }

 private:
  RayHit trace(double x, double y) const {
    RayHit out;
    SurfaceHit hit;
    if (intersect(scene_, camera_.ray_origin(x, y), camera_.ray_direction(), &hit)) {
      out.hit = true;
      out.face = hit.face;
      out.theta = hit.theta;
      local_directions(hit, light_, view_, &out.l, &out.v);
    }
    return out;
  }
  const Scene& scene_;
  const Camera& camera_;
  const Vec3<double>&light_, &view_;
  int s_;
};

// The rays of a TracedView, looked up.
class StoredRays {
 public:
  explicit StoredRays(const TracedView& t) : t_(t) {}
  RayHit centre(int px, int py) const { return t_.rays[first(px, py)]; }
  RayHit sample(int px, int py, int sx, int sy) const {
    return t_.rays[first(px, py) + 1 + static_cast<size_t>(sy) * t_.samples + sx];
  }

 private:
  size_t first(int px, int py) const {
    return (static_cast<size_t>(py) * t_.width + px) * t_.rays_per_pixel();
  }
  const TracedView& t_;
};

// The image under a shader (local L, V -> PointShade) of the rays `rays` gives, into `out`
// (from blank_render); `too_large` explains a pixel beyond a 32-bit float and throws. One
// template for traced and stored rays: a model renders the same either way, bit for bit.
template <typename Shader, typename TooLarge, typename Rays>
void shade_rays(const Shader& shade, const TooLarge& too_large, const Rays& rays,
                const RenderOptions& options, Render* render) {
  Render& out = *render;
  const int s = options.samples;
  InterruptPoll poll(options.interrupted, kRaySamplesPerAsk);
  // A pixel is a 32-bit float: a value beyond one is refused, naming the model's term that
  // makes it so, rather than stored as infinity.
  const auto pixel = [&](double value, int px, int py) {
    if (!(std::fabs(value) <= std::numeric_limits<float>::max())) too_large(value, px, py);
    return static_cast<float>(value);
  };
  for (int py = 0; py < options.height; ++py) {
    for (int px = 0; px < options.width; ++px) {
      poll.done(static_cast<std::uint64_t>(s) * s);
      const size_t i = out.index(px, py);
      const RayHit hit = rays.centre(px, py);
      if (hit.hit) {
        const PointShade centre = shade(hit.l, hit.v);
        out.face[i] = hit.face;
        out.theta[i] = hit.theta;
        out.lobe[i] = centre.lobe;
        if (s == 1) {
          for (int ch = 0; ch < 3; ++ch) out.image.at(px, py)[ch] = pixel(centre.rgb[ch], px, py);
          continue;
        }
      } else if (s == 1) {
        for (int ch = 0; ch < 3; ++ch) out.image.at(px, py)[ch] = options.background[ch];
        continue;
      }
      // Regular s x s grid of samples inside the pixel, box-filtered.
      std::array<double, 3> sum{0.0, 0.0, 0.0};
      for (int sy = 0; sy < s; ++sy) {
        for (int sx = 0; sx < s; ++sx) {
          const RayHit sample = rays.sample(px, py, sx, sy);
          if (sample.hit) {
            const PointShade p = shade(sample.l, sample.v);
            for (int ch = 0; ch < 3; ++ch) sum[ch] += p.rgb[ch];
          } else {
            for (int ch = 0; ch < 3; ++ch) sum[ch] += options.background[ch];
          }
        }
      }
      for (int ch = 0; ch < 3; ++ch) {
        out.image.at(px, py)[ch] = pixel(sum[ch] / (s * s), px, py);
      }
    }
  }
}

// The image of `scene` under a shader, each ray traced as it is shaded.
template <typename Shader, typename TooLarge>
Render render_with(const Shader& shade, const TooLarge& too_large, const Scene& scene,
                   const Vec3<double>& light, const Vec3<double>& view,
                   const RenderOptions& options) {
  Render out = blank_render(scene, light, view, options);
  shade_rays(shade, too_large, LiveRays(out, options.samples), options, &out);
  return out;
}

// The same of a view traced before.
template <typename Shader, typename TooLarge>
Render render_with(const Shader& shade, const TooLarge& too_large, const TracedView& traced,
                   const RenderOptions& options) {
  if (options.width != traced.width || options.height != traced.height ||
      options.samples != traced.samples) {
    throw Error("a traced view of " + std::to_string(traced.width) + "x" +
                std::to_string(traced.height) + " pixels, " + std::to_string(traced.samples) +
                " samples a side, cannot be rendered at " + std::to_string(options.width) + "x" +
                std::to_string(options.height) + ", " + std::to_string(options.samples));
  }
  Render out = blank_render(traced.scene, traced.light, traced.view, options);
  shade_rays(shade, too_large, StoredRays(traced), options, &out);
  return out;
}

// Why a model's pixel is refused: require_representable names the model's largest term.
auto model_too_large(const ModelParams& params) {
  return [&params](double value, int px, int py) {
    require_representable(
        params, value,
        "the render's pixel (" + std::to_string(px) + ", " + std::to_string(py) + ")", "",
        std::numeric_limits<float>::max(), "a 32-bit float");
  };
}

void check_material(const MicrofacetMaterial& material) {
  const auto finite_positive = [](double x) { return x > 0.0 && std::isfinite(x); };
  if (!finite_positive(material.alpha_u) || !finite_positive(material.alpha_v) ||
      !std::isfinite(material.psi) || (material.channels != 1 && material.channels != 3)) {
    throw Error("a renderer's material needs roughnesses > 0, a finite psi and 1 or 3 channels");
  }
  for (int c = 0; c < material.channels; ++c) {
    if (!(material.ks[c] >= 0.0 && std::isfinite(material.ks[c]) && material.kd[c] >= 0.0 &&
          std::isfinite(material.kd[c]))) {
      throw Error("a renderer's material needs ks and kd >= 0 and finite");
    }
  }
}

void material_too_large(double value, int px, int py) {
  throw Error("the material's pixel (" + std::to_string(px) + ", " + std::to_string(py) + ") is " +
              format_sig(value) + ", more than a 32-bit float holds");
}

}  // namespace

Render render(const ModelParams& params, const Scene& scene, const Vec3<double>& light,
              const Vec3<double>& view, const RenderOptions& options) {
  validate(params);
  Render out =
      render_with(ModelShader{params}, model_too_large(params), scene, light, view, options);
  out.params = params;
  return out;
}

Render render(const ModelParams& params, const TracedView& traced, const RenderOptions& options) {
  validate(params);
  Render out = render_with(ModelShader{params}, model_too_large(params), traced, options);
  out.params = params;
  return out;
}

Render render(const MicrofacetMaterial& material, const Scene& scene, const Vec3<double>& light,
              const Vec3<double>& view, const RenderOptions& options) {
  check_material(material);
  Render out =
      render_with(MaterialShader{material}, material_too_large, scene, light, view, options);
  out.material = material;
  return out;
}

Render render(const MicrofacetMaterial& material, const TracedView& traced,
              const RenderOptions& options) {
  check_material(material);
  Render out = render_with(MaterialShader{material}, material_too_large, traced, options);
  out.material = material;
  return out;
}

std::size_t traced_view_bytes(const RenderOptions& options) {
  const std::size_t per_pixel =
      options.samples <= 1 ? 1 : 1 + static_cast<std::size_t>(options.samples) * options.samples;
  return static_cast<std::size_t>(std::max(options.width, 0)) *
         static_cast<std::size_t>(std::max(options.height, 0)) * per_pixel * sizeof(RayHit);
}

TracedView trace_view(const Scene& scene, const Vec3<double>& light, const Vec3<double>& view,
                      const RenderOptions& options) {
  TracedView out;
  set_view(scene, light, view, options, &out);
  out.width = options.width;
  out.height = options.height;
  out.samples = options.samples;
  const size_t per_pixel = out.rays_per_pixel();
  const size_t n = static_cast<size_t>(out.width) * out.height * per_pixel;
  allocate_or_explain(
      static_cast<double>(n) * sizeof(RayHit),
      "the rays of a " + std::to_string(out.width) + "x" + std::to_string(out.height) + " view",
      [&] { resize_huge(out.rays, n, "the rays of a view"); });
  Render frame;  // the scene, camera and directions LiveRays reads
  frame.scene = out.scene;
  frame.camera = out.camera;
  frame.light = out.light;
  frame.view = out.view;
  const LiveRays rays(frame, out.samples);
  InterruptPoll poll(options.interrupted, kRaySamplesPerAsk);
  const int s = out.samples;
  for (int py = 0; py < out.height; ++py) {
    for (int px = 0; px < out.width; ++px) {
      poll.done(per_pixel);
      RayHit* at = &out.rays[(static_cast<size_t>(py) * out.width + px) * per_pixel];
      at[0] = rays.centre(px, py);
      if (s == 1) continue;
      for (int sy = 0; sy < s; ++sy) {
        for (int sx = 0; sx < s; ++sx) at[1 + sy * s + sx] = rays.sample(px, py, sx, sy);
      }
    }
  }
  return out;
}

DirectionPairs seen_pairs(const Scene& scene, const Vec3<double>& light, const Vec3<double>& view,
                          int width, int height) {
  const Vec3<double> l_world = unit_or_throw(light, "light"), v_world = unit_or_throw(view, "view");
  const Camera camera = make_camera(scene, v_world, width, height);
  DirectionPairs out;
  for (int py = 0; py < height; ++py) {
    for (int px = 0; px < width; ++px) {
      SurfaceHit hit;
      if (!intersect(scene, camera.ray_origin(px + 0.5, py + 0.5), camera.ray_direction(), &hit)) {
        continue;
      }
      Vec3<double> l, v;
      local_directions(hit, l_world, v_world, &l, &v);
      if (!(l.z() > 0.0) || !(v.z() > 0.0)) continue;
      out.light.push_back(l);
      out.view.push_back(v);
      out.weight.push_back(1.0);
    }
  }
  return out;
}

ModelParams with_specular_peak(const ModelParams& params, double peak) {
  if (!(peak >= 0.0) || !std::isfinite(peak)) throw Error("specular peak must be >= 0 and finite");
  ModelParams out = params;
  for (int ch = 0; ch < kMaxChannels; ++ch) out.ks[ch] = peak / (2.0 * params.s3);
  return out;
}

}  // namespace anisofit
