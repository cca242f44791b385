// Renders of brushed objects under one reflection model (docs/models.md claim 1 and figure 17).
//
// World frame: right-handed, y up. A direction given as (theta, phi) in degrees is
//   world_direction(theta, phi) = (sin theta cos phi, cos theta, sin theta sin phi),
// theta measured from +y (0 = straight above, 90 = horizontal), phi from +x towards +z.
// Light and eye are distant: L and V are the same at every point (both point away from the
// surface, V towards the eye).
//
// Scenes (all of unit radius):
//   cylinder  axis y, origin at the centre of the top face, body y in [-height, 0].
//             A point at angle theta from the x axis lies along (cos theta, 0, sin theta),
//             theta = atan2(z, x). Top face brushed in concentric circles, side brushed
//             around the circumference (docs/models.md claim 1):
//               top   u = (-sin t, 0, cos t)  v = (cos t, 0, sin t)  w = (0, 1, 0)
//               side  u = (-sin t, 0, cos t)  v = (0, -1, 0)         w = (cos t, 0, sin t)
//             The bottom face (not in the paper; seen only from below) mirrors the top:
//               bottom u = (-sin t, 0, cos t)  w = (0, -1, 0)  v = w x u.
//   disk      the top face alone (an infinitely thin disk at y = 0, facing +y).
//   sphere    centre at the origin, straight brushing: the scratch direction at a point
//             with normal n is the world x axis projected onto the tangent plane,
//             u = (x - (x.n) n) / |x - (x.n) n|, w = n. At the two poles n = +-x the
//             projection vanishes; there u is taken as the world z axis (itself tangent at
//             the poles), a single point whose shading is then well defined but arbitrary.
// In every case the model's local frame is x = u (scratch), y = w x u = v, z = w (normal),
// a right-handed orthonormal frame; L and V are expressed in it and the model is called.
//
// Shading: direct light from one distant light of unit intensity plus the model's ambient
// ka. Where N.L <= 0 or N.V <= 0 the direct terms are 0 (the only shadowing: no cast
// shadows, no interreflection) and only ka remains. The lobe buffer holds the lobe value
// (ks-free) of the ray through the pixel centre, 0 where the direct terms are 0.
//
// Camera: orthographic, looking along -V. Image right = normalise(y x V) (horizontal), image
// up = V x right; when V is vertical, right = normalise(-z x V). The view is fitted to the
// projected outline of the object with a 6% margin; pixels are square.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string_view>
#include <vector>

#include "brdf/frame.h"
#include "brdf/ggx.h"
#include "brdf/params.h"
#include "render/image_io.h"

namespace anisofit {

Vec3<double> world_direction(double theta_deg, double phi_deg);
// The same for a direction a user gives (`what` names it in the refusal, "--light", "light"):
// throws Error unless theta is in [0, 180] degrees.
Vec3<double> user_world_direction(std::string_view what, double theta_deg, double phi_deg);

enum class SceneKind { kCylinder, kSphere, kDisk };
std::string_view scene_name(SceneKind kind);       // "cylinder", "sphere", "disk"
SceneKind scene_from_name(std::string_view name);  // throws Error naming the accepted names

struct Scene {
  SceneKind kind = SceneKind::kCylinder;
  double height = 1.0;  // cylinder height (> 0); the radius is 1
};

enum class Face : std::uint8_t { kBackground = 0, kTop = 1, kSide = 2, kBottom = 3, kSphere = 4 };
std::string_view face_name(Face face);  // "background", "top", "side", "bottom", "sphere"

// The nearest surface point along a ray, with its brushing frame.
struct SurfaceHit {
  Face face = Face::kBackground;
  double t = 0.0;        // ray parameter of the hit
  Vec3<double> point;    // world position
  Vec3<double> u, v, w;  // scratch direction, across the scratches, normal (world)
  double theta = 0.0;    // surface angle atan2(z, x) of the point, radians in (-pi, pi]
};

// Nearest hit with t > 0 of the ray origin + t direction (direction unit). False if none.
bool intersect(const Scene& scene, const Vec3<double>& origin, const Vec3<double>& direction,
               SurfaceHit* hit);

// Brushing frame (u, v, w) at a point of a face, as listed above.
void brushing_frame(Face face, const Vec3<double>& point, Vec3<double>* u, Vec3<double>* v,
                    Vec3<double>* w);

struct Camera {
  Vec3<double> view;        // towards the eye (unit); rays travel along -view
  Vec3<double> right;       // image x axis (world, unit)
  Vec3<double> up;          // image up (world, unit); image y grows downwards
  Vec3<double> centre;      // world point at the image centre
  double pixel_size = 0.0;  // world length of one pixel side
  double distance = 0.0;    // rays start this far from the image plane through `centre`
  int width = 0, height = 0;

  // Start of the ray through image position (px, py), in pixels from the top-left corner
  // (pixel (i, j) covers [i, i + 1) x [j, j + 1); its centre is (i + 0.5, j + 0.5)).
  Vec3<double> ray_origin(double px, double py) const;
  Vec3<double> ray_direction() const { return -view; }
  // Image position (px, py), in the same pixel units, of a world point.
  Eigen::Vector2d project(const Vec3<double>& point) const;
};

// Refuses (Error) what render() refuses of a scene and an image size: a size below 1 or above
// 16384 pixels a side, a cylinder height <= 0 or not finite.
void check_scene_and_size(const Scene& scene, int width, int height);

// Camera looking along -view whose image (width x height pixels) holds the whole object.
Camera make_camera(const Scene& scene, const Vec3<double>& view, int width, int height);

struct RenderOptions {
  int width = 256;
  int height = 256;
  int samples = 1;  // samples per pixel along each axis (samples^2 in a regular grid)
  std::array<float, 3> background{0.0f, 0.0f, 0.0f};  // linear RGB where no surface is hit
  // Asked every few thousand ray samples (core/interrupt.h); true stops the render, which
  // throws Interrupted. Empty: never asked.
  std::function<bool()> interrupted;
};

// A background a user gives, one linear value or three (r, g, b), each finite and in
// [0, kMaxBackground] (beyond it the value would not survive as a 32-bit float). Throws Error
// naming `what` ("--background", "background") otherwise.
inline constexpr double kMaxBackground = 1e30;
std::array<float, 3> user_background(std::string_view what, const std::vector<double>& values);

// The largest job a front end renders unless told to go past it (the command line's --force,
// Python's force=True): ray samples (pixels x samples^2 over every image) and bytes of image
// memory (the linear image, a tone-mapped copy and the per-image renders).
inline constexpr double kMaxRaySamples = 2e9;
inline constexpr double kMaxImageBytes = 4.0 * 1024 * 1024 * 1024;
// Refuses `images` renders of `options` side by side beyond either limit: throws Error with
// what the job asks for and the limits, to which the caller adds how to go past them.
void check_render_work(int images, const RenderOptions& options);

// Refuses an image with pixels that are not finite (a model that overflows a 32-bit float at
// its parameters): throws Error with their count. Renders are written and returned only after.
void require_finite_pixels(const RgbImage& image);

// A rendered image and the per-pixel buffers of the ray through each pixel centre.
struct Render {
  RgbImage image;             // linear RGB; 1-channel models are grey
  std::vector<Face> face;     // width * height, row-major from the top
  std::vector<double> theta;  // surface angle of the hit (radians, (-pi, pi]); NaN on background
  std::vector<double> lobe;   // lobe value at the hit; 0 where unlit, unseen or background
  ModelParams params;         // the model rendered (default for a material)
  std::optional<MicrofacetMaterial> material;  // the renderer's material rendered, if that
  Scene scene;
  Camera camera;
  Vec3<double> light, view;  // unit, world

  int width() const { return image.width; }
  int height() const { return image.height; }
  size_t index(int x, int y) const { return static_cast<size_t>(y) * image.width + x; }
};

// Renders `scene` under `params` for distant light and eye directions (world, need not be
// unit; they are normalised). Throws Error for invalid parameters (validate()), a size
// below 1 or above 16384, a sample count below 1 or above 64, a cylinder height <= 0,
// zero/NaN directions, or a pixel beyond a 32-bit float (require_representable, naming the
// model's largest term); Interrupted when options.interrupted asks it to stop.
Render render(const ModelParams& params, const Scene& scene, const Vec3<double>& light,
              const Vec3<double>& view, const RenderOptions& options);

// The same scene under a renderer's material (brdf/ggx.h, as export/renderer.h writes it): each
// pixel its BRDF times cos theta_i under the unit light, no ambient term; `lobe` holds the GGX
// term (ks-free) times cos theta_i. Throws Error for roughnesses <= 0, negative or non-finite
// albedos, and the same image and scene limits as above.
Render render(const MicrofacetMaterial& material, const Scene& scene, const Vec3<double>& light,
              const Vec3<double>& view, const RenderOptions& options);

// One ray of a view: whether it hit the object, the face and surface angle of the hit, and
// the light and view directions in the hit's brushing frame.
struct RayHit {
  bool hit = false;
  Face face = Face::kBackground;
  double theta = 0.0;
  Vec3<double> l = Vec3<double>::Zero(), v = Vec3<double>::Zero();
};

// The rays of a view of a scene, traced once, for a view rendered under several models: per
// pixel (row-major from the top) the ray through its centre, then, with samples > 1, those of
// its samples x samples grid. About 64 bytes a ray (16 MB for 256 x 256 pixels at 2 x 2).
struct TracedView {
  Scene scene;
  Camera camera;
  Vec3<double> light, view;  // unit, world
  int width = 0, height = 0, samples = 1;
  std::vector<RayHit> rays;
  std::size_t rays_per_pixel() const {
    return samples == 1 ? 1 : 1 + static_cast<std::size_t>(samples) * samples;
  }
};

// The bytes trace_view takes for a view of options' size and samples.
std::size_t traced_view_bytes(const RenderOptions& options);

// Traces the rays of a view as render() would: throws what render() throws of the scene, the
// size, the samples and the directions, OutOfMemory when the rays do not fit, Interrupted
// when options.interrupted asks it to stop.
TracedView trace_view(const Scene& scene, const Vec3<double>& light, const Vec3<double>& view,
                      const RenderOptions& options);
// render() of a traced view: the same image and buffers, bit for bit, as render() of its
// scene and directions, without tracing the rays again. options.width, height and samples
// must be the view's (Error otherwise); background and interrupted are taken from options.
Render render(const ModelParams& params, const TracedView& traced, const RenderOptions& options);
Render render(const MicrofacetMaterial& material, const TracedView& traced,
              const RenderOptions& options);

// The pairs of local light and view directions (each hit's brushing frame) that the pixel
// centres of a width x height view of `scene` see where both are above the surface, one per
// pixel, weight 1: what a render of the scene asks of a model.
DirectionPairs seen_pairs(const Scene& scene, const Vec3<double>& light, const Vec3<double>& view,
                          int width, int height);

// The same model with ks set, in every channel, so that the lobe's peak ks * 2 s3 (reached
// where H is the normal) equals `peak`. Lets a row of materials share one display range.
ModelParams with_specular_peak(const ModelParams& params, double peak);

}  // namespace anisofit
