// Renders of brushed objects: frames, docs/models.md claim 1 on the rendered cylinder, EXR and PNG
// output, and the render command's errors.
#include "render/render.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <sstream>
#include <string>

#include "brdf/params.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "render/highlight.h"
#include "render/image_compare.h"
#include "render/image_io.h"

namespace anisofit {
namespace {

namespace fs = std::filesystem;

constexpr int kSize = 96;  // small: the suite also runs under sanitizers

// A fresh empty directory per test, removed afterwards.
class RenderFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("anisofit_render_test_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::vector<std::string> listing() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir_)) names.push_back(entry.path().filename());
    return names;
  }
  fs::path dir_;
};

ModelParams takagi(double a, double b, double c) {
  return params_from_assignments(Lobe::kTakagi, {"a=" + std::to_string(a), "b=" + std::to_string(b),
                                                 "c=" + std::to_string(c)});
}

ModelParams ohira(double p, double q, double r) {
  return params_from_assignments(
      Lobe::kOhira, {"p=" + std::to_string(p), "q=" + std::to_string(q), "r=" + std::to_string(r)});
}

Render render_cylinder(const ModelParams& params, double light_theta, double light_phi,
                       double view_theta, double view_phi, int size = kSize) {
  RenderOptions options;
  options.width = options.height = size;
  return render(params, Scene{}, world_direction(light_theta, light_phi),
                world_direction(view_theta, view_phi), options);
}

double wrap_180(double d) {
  d = std::remainder(d, 360.0);
  return d <= -180.0 ? d + 360.0 : d;
}

// Runs the anisofit binary with `arguments`; returns the exit status, stderr in *err.
int run_cli(const std::string& arguments, const std::string& scratch, std::string* err) {
  const std::string err_file = scratch + "/stderr.txt";
  const std::string command =
      std::string(ANISOFIT_BINARY) + " " + arguments + " >/dev/null 2>" + err_file;
  const int status = std::system(command.c_str());
  std::ifstream in(err_file);
  std::stringstream ss;
  ss << in.rdbuf();
  *err = ss.str();
  fs::remove(err_file);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The brushing frames are exactly those of docs/models.md claim 1 and right-handed
// (u x v = w, orthonormal) on every face, including the sphere's straight brushing.
TEST(BrushingFrame, MatchesClaimOneAndIsRightHanded) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  for (int i = 0; i < 200; ++i) {
    const double t = angle(rng);
    const double c = std::cos(t), s = std::sin(t);
    Vec3<double> u, v, w;
    brushing_frame(Face::kTop, Vec3<double>(0.7 * c, 0.0, 0.7 * s), &u, &v, &w);
    EXPECT_NEAR((u - Vec3<double>(-s, 0, c)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((v - Vec3<double>(c, 0, s)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((w - Vec3<double>(0, 1, 0)).norm(), 0.0, 1e-12);
    brushing_frame(Face::kSide, Vec3<double>(c, -0.4, s), &u, &v, &w);
    EXPECT_NEAR((u - Vec3<double>(-s, 0, c)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((v - Vec3<double>(0, -1, 0)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((w - Vec3<double>(c, 0, s)).norm(), 0.0, 1e-12);
    for (const Face face : {Face::kTop, Face::kSide, Face::kBottom, Face::kSphere}) {
      const double e = std::acos(2.0 * (i + 0.5) / 200.0 - 1.0);  // sphere: all latitudes
      const Vec3<double> p = face == Face::kSphere
                                 ? Vec3<double>(std::cos(e), std::sin(e) * c, std::sin(e) * s)
                                 : Vec3<double>(c, face == Face::kBottom ? -1.0 : 0.0, s);
      brushing_frame(face, p, &u, &v, &w);
      EXPECT_NEAR(u.norm(), 1.0, 1e-12);
      EXPECT_NEAR(w.norm(), 1.0, 1e-12);
      EXPECT_NEAR(u.dot(w), 0.0, 1e-12);
      EXPECT_NEAR((u.cross(v) - w).norm(), 0.0, 1e-12) << face_name(face);
      EXPECT_NEAR((w.cross(u) - v).norm(), 0.0, 1e-12) << face_name(face);
    }
  }
  // Sphere: the scratch direction is the world x axis projected on the tangent plane.
  Vec3<double> u, v, w;
  const Vec3<double> n = Vec3<double>(0.3, 0.5, 0.8).normalized();
  brushing_frame(Face::kSphere, n, &u, &v, &w);
  const Vec3<double> x(1, 0, 0);
  EXPECT_NEAR((u - (x - x.dot(n) * n).normalized()).norm(), 0.0, 1e-12);
}

// world_direction: theta from +y, phi from +x towards +z.
TEST(WorldDirection, ThetaFromUpPhiFromXTowardsZ) {
  EXPECT_NEAR((world_direction(0, 123) - Vec3<double>(0, 1, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((world_direction(90, 0) - Vec3<double>(1, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((world_direction(90, 90) - Vec3<double>(0, 0, 1)).norm(), 0.0, 1e-12);
}

struct Config {
  double light_theta, light_phi, view_theta, view_phi;
};

// Light/view pairs with hx, hy, hz > 0 whose top face and side at theta = alpha are seen and lit.
const Config kConfigs[] = {{50, 20, 60, 90}, {60, 0, 50, 90},  {45, -10, 55, 100},
                           {55, 10, 40, 80}, {70, 20, 60, 60}, {40, 60, 65, 30}};

// Claim 1 on the rendered T cylinder: the top highlights lie at alpha and alpha + 180 and the
// side highlight at alpha, each within the angle one pixel subtends there, for several
// shapes, both for the brightest pixel alone and for the refined centre. The brightest top
// pixel also reaches the claimed peak 2 (hy/c) / ((hx^2 + hz^2)/b^2 + hy^2/c^2).
TEST(CylinderHighlights, TakagiTopAndSideLineUpAtAlpha) {
  for (const ModelParams& params :
       {takagi(0.3, 0.6, 1.0), takagi(0.5, 5, 40), takagi(0.1, 0.3, 1)}) {
    for (const Config& c : kConfigs) {
      SCOPED_TRACE(testing::Message()
                   << "a=" << params.s1 << " b=" << params.s2 << " c=" << params.s3 << " light "
                   << c.light_theta << "," << c.light_phi << " view " << c.view_theta << ","
                   << c.view_phi);
      const Render r =
          render_cylinder(params, c.light_theta, c.light_phi, c.view_theta, c.view_phi);
      const CylinderHighlights h = measure_cylinder_highlights(r);
      ASSERT_GT(h.half_vector.x(), 0.0);
      ASSERT_GT(h.half_vector.y(), 0.0);
      ASSERT_GT(h.half_vector.z(), 0.0);
      ASSERT_TRUE(h.alpha_defined);
      // The side at theta = alpha is lit and seen (else its brightest point is a terminator).
      const double alpha = h.alpha_deg * kDegToRad;
      const Vec3<double> normal(std::cos(alpha), 0.0, std::sin(alpha));
      ASSERT_GT(normal.dot(r.light), 0.1);
      ASSERT_GT(normal.dot(r.view), 0.1);
      ASSERT_GT(r.view.y(), 0.1);
      for (const FaceHighlight* f : {&h.top, &h.top_opposite, &h.side}) {
        ASSERT_TRUE(f->found);
        EXPECT_TRUE(f->within_one_pixel()) << "measured " << f->theta_deg << " expected "
                                           << f->expected_deg << " pixel " << f->pixel_angle_deg;
        EXPECT_LE(std::abs(wrap_180(f->peak_pixel_theta_deg - f->expected_deg)),
                  f->pixel_angle_deg);
        EXPECT_GT(f->pixel_angle_deg, 0.0);
        EXPECT_LT(f->pixel_angle_deg, 10.0);
      }
      EXPECT_NEAR(wrap_180(h.top_opposite.expected_deg - h.top.expected_deg), 180.0, 1e-9);
      EXPECT_TRUE(h.aligned) << h.side_minus_top_deg;
      const double hx = h.half_vector.x(), hy = h.half_vector.y(), hz = h.half_vector.z();
      const double b = params.s2, cc = params.s3;
      const double peak = 2.0 * (hy / cc) / ((hx * hx + hz * hz) / (b * b) + hy * hy / (cc * cc));
      EXPECT_LE(h.top.lobe, peak * (1 + 1e-12));
      EXPECT_GE(h.top.lobe, peak * 0.99);
    }
  }
}

// Model O on the same cylinder: for this light and view its top and side highlights both
// exist but do not line up (they differ by many pixel angles), while T's do.
TEST(CylinderHighlights, OhiraTopAndSideDoNotLineUp) {
  const Render o = render_cylinder(ohira(5, 20, 40), 60, 0, 50, 90);
  const CylinderHighlights ho = measure_cylinder_highlights(o);
  ASSERT_TRUE(ho.top.found);
  ASSERT_TRUE(ho.side.found);
  ASSERT_TRUE(ho.comparable);
  EXPECT_FALSE(ho.aligned);
  EXPECT_GT(std::abs(ho.side_minus_top_deg),
            3 * (ho.top.pixel_angle_deg + ho.side.pixel_angle_deg));
  EXPECT_FALSE(ho.top.within_one_pixel());

  const CylinderHighlights ht =
      measure_cylinder_highlights(render_cylinder(takagi(0.5, 5, 40), 60, 0, 50, 90));
  EXPECT_TRUE(ht.aligned);
}

// The disk is the top face alone: its highlights follow claim 1 and there is no side.
TEST(CylinderHighlights, DiskHasTopHighlightsOnly) {
  RenderOptions options;
  options.width = options.height = kSize;
  const Render r = render(takagi(0.3, 0.6, 1), Scene{SceneKind::kDisk, 1.0},
                          world_direction(50, 20), world_direction(60, 90), options);
  for (const Face f : r.face) EXPECT_TRUE(f == Face::kBackground || f == Face::kTop);
  const CylinderHighlights h = measure_cylinder_highlights(r);
  EXPECT_TRUE(h.top.within_one_pixel());
  EXPECT_TRUE(h.top_opposite.within_one_pixel());
  EXPECT_FALSE(h.side.found);
  EXPECT_FALSE(h.comparable);
}

// The only shadowing is the cosine test: with the light below every face seen, the direct
// terms vanish everywhere (lobe 0, image 0) and only the ambient ka remains.
TEST(Shading, LightBelowLeavesOnlyAmbient) {
  ModelParams p = takagi(0.3, 0.6, 1);
  p.kd = {0.5, 0.5, 0.5};
  RenderOptions options;
  options.width = options.height = kSize;
  const Vec3<double> below(0.0, -1.0, 0.0);
  const Render dark = render(p, Scene{}, below, world_direction(30, 90), options);
  for (size_t i = 0; i < dark.lobe.size(); ++i) {
    EXPECT_EQ(dark.lobe[i], 0.0);
    EXPECT_EQ(dark.image.pixels[3 * i], 0.0f);
  }
  p.ka = {0.125, 0.125, 0.125};
  const Render ambient = render(p, Scene{}, below, world_direction(30, 90), options);
  for (size_t i = 0; i < ambient.face.size(); ++i) {
    EXPECT_EQ(ambient.image.pixels[3 * i], ambient.face[i] == Face::kBackground ? 0.0f : 0.125f);
  }
}

// The sphere's straight brushing is singular at the poles n = +-x: viewed along x, with the
// pole in the middle of the image, every pixel is still finite and the pole is shaded.
TEST(Shading, SpherePoleIsFinite) {
  ModelParams p = takagi(0.2, 0.5, 1);
  p.kd = {0.2, 0.2, 0.2};
  RenderOptions options;
  options.width = options.height = 33;  // odd: a pixel centre lies on the pole
  const Render r = render(p, Scene{SceneKind::kSphere, 1.0}, world_direction(90, 0),
                          world_direction(90, 0), options);
  for (const float v : r.image.pixels) EXPECT_TRUE(std::isfinite(v));
  EXPECT_EQ(r.face[r.index(16, 16)], Face::kSphere);
  EXPECT_GT(r.image.at(16, 16)[0], 0.0f);
}

// An EXR written by write_exr reads back through OpenEXR bit for bit (three distinct channels,
// a non-square image, values that are not representable in half precision).
TEST_F(RenderFiles, ExrRoundTripIsExact) {
  ModelParams p = params_from_assignments(
      Lobe::kTakagi, {"a=0.3", "b=0.6", "c=1", "kd=0.5,0.2,0.1", "ks=0.9,0.7,0.3"});
  RenderOptions options;
  options.width = 41;
  options.height = 23;
  Render r = render(p, Scene{}, world_direction(50, 20), world_direction(60, 90), options);
  r.image.at(0, 0)[0] = 1.0f / 3.0f;
  r.image.at(40, 22)[2] = 123456.789f;
  write_exr(path("out.exr"), r.image);
  const RgbImage back = read_exr(path("out.exr"));
  ASSERT_EQ(back.width, 41);
  ASSERT_EQ(back.height, 23);
  ASSERT_EQ(back.pixels.size(), r.image.pixels.size());
  for (size_t i = 0; i < back.pixels.size(); ++i) ASSERT_EQ(back.pixels[i], r.image.pixels[i]) << i;
  EXPECT_EQ(listing(), std::vector<std::string>{"out.exr"});  // no temporary left behind
}

// write_png writes an 8-bit image of the right size; the tone map is exposure, clamp, sRGB.
TEST_F(RenderFiles, PngIsWrittenAndToneMapped) {
  RgbImage image(4, 2);
  const float values[4] = {0.0f, 0.5f, 1.0f, 7.0f};
  for (int x = 0; x < 4; ++x) {
    for (int ch = 0; ch < 3; ++ch) image.at(x, 0)[ch] = image.at(x, 1)[ch] = values[x];
  }
  image.at(0, 1)[0] = 1.0f;  // pure red pixel: checks the channel order
  write_png(path("out.png"), image);
  const cv::Mat read = cv::imread(path("out.png"), cv::IMREAD_COLOR);
  ASSERT_FALSE(read.empty());
  EXPECT_EQ(read.cols, 4);
  EXPECT_EQ(read.rows, 2);
  EXPECT_EQ(read.at<cv::Vec3b>(0, 0)[0], 0);
  EXPECT_EQ(read.at<cv::Vec3b>(0, 1)[0], 188);  // srgb(0.5) = 0.7354
  EXPECT_EQ(read.at<cv::Vec3b>(0, 2)[0], 255);
  EXPECT_EQ(read.at<cv::Vec3b>(0, 3)[0], 255);                // clamped
  EXPECT_EQ(read.at<cv::Vec3b>(1, 0), cv::Vec3b(0, 0, 255));  // BGR
  const cv::Mat reinhard = tone_map(image, ToneMap{1.0, ToneCurve::kReinhard});
  EXPECT_EQ(reinhard.at<cv::Vec3b>(0, 2)[0], 188);  // 1 / (1 + 1) = 0.5
  EXPECT_EQ(listing(), std::vector<std::string>{"out.png"});
}

// encode_png keeps every pixel of a grey, a BGR and a BGRA image, including rows of a view
// into a wider image (a stride that is not the width), as an independent decoder (OpenCV's
// imgcodecs) reads them back; a type it cannot write is refused with a sentence.
TEST(Png, EncodedImagesDecodeToTheSamePixels) {
  std::mt19937 random(7);
  std::uniform_int_distribution<int> byte(0, 255);
  for (const int type : {CV_8UC1, CV_8UC3, CV_8UC4}) {
    cv::Mat wide(5, 9, type);
    for (int y = 0; y < wide.rows; ++y) {
      for (int x = 0; x < wide.cols * wide.channels(); ++x)
        wide.ptr<unsigned char>(y)[x] = byte(random);
    }
    const cv::Mat view = wide(cv::Rect(2, 1, 6, 3));  // rows 9 pixels apart
    const std::vector<unsigned char> bytes = encode_png(view);
    const cv::Mat read = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
    ASSERT_EQ(read.type(), type);
    ASSERT_EQ(read.size(), view.size());
    EXPECT_EQ(cv::norm(read, view, cv::NORM_INF), 0.0) << "type " << type;
  }
  EXPECT_THROW(encode_png(cv::Mat(2, 2, CV_32FC3)), Error);
  EXPECT_THROW(encode_png(cv::Mat()), Error);
}

// Writing into a missing directory throws Error and creates nothing; a failed write never
// replaces or damages an existing file and leaves no temporary file.
TEST_F(RenderFiles, FailedWritesLeaveNothing) {
  RgbImage image(3, 3);
  EXPECT_THROW(write_exr(path("missing/out.exr"), image), Error);
  EXPECT_THROW(write_png(path("missing/out.png"), image), Error);
  EXPECT_FALSE(fs::exists(path("missing")));
  EXPECT_TRUE(listing().empty());

  image.at(1, 1)[1] = 0.25f;
  write_exr(path("keep.exr"), image);
  const auto size = fs::file_size(path("keep.exr"));
  EXPECT_THROW(write_exr(path("keep.exr"), RgbImage()), Error);  // empty image: refused
  EXPECT_EQ(fs::file_size(path("keep.exr")), size);
  EXPECT_EQ(read_exr(path("keep.exr")).at(1, 1)[1], 0.25f);
  EXPECT_EQ(listing(), std::vector<std::string>{"keep.exr"});
  EXPECT_THROW(read_exr(path("missing.exr")), Error);
}

// The render command: a good run writes both files and prints the highlights; malformed
// sizes and angles and missing output directories are errors (status 1) that leave no file;
// a light below every face is fine.
TEST_F(RenderFiles, CommandValidatesAndLeavesNoPartialOutput) {
  std::string err;
  const std::string base = "render --model takagi --param a=0.3 b=0.6 c=1 --size 32x24 ";
  EXPECT_EQ(run_cli(base + "--light 50,20 --view 60,90 --out " + path("a.exr") + " --png " +
                        path("a.png") + " --json",
                    dir_.string(), &err),
            0)
      << err;
  EXPECT_TRUE(fs::exists(path("a.exr")));
  EXPECT_TRUE(fs::exists(path("a.png")));
  EXPECT_EQ(read_exr(path("a.exr")).width, 32);
  EXPECT_EQ(
      run_cli(base + "--light 180,0 --view 60,90 --out " + path("below.exr"), dir_.string(), &err),
      0)
      << err;
  fs::remove(path("a.exr")), fs::remove(path("a.png")), fs::remove(path("below.exr"));

  // A malformed option value is a usage error (exit 2, CLI11 checks the syntax); a well-formed
  // value outside the documented range is a user error (exit 1). Both name the option.
  const struct {
    std::string args, message;
    int code;
  } bad[] = {
      {"--light 50,20 --view 60,90 --size 0x10", "--size", 2},
      {"--light 50,20 --view 60,90 --size abc", "--size", 2},
      {"--light 50 --view 60,90", "--light", 2},
      {"--light 50,20 --view 60,abc", "--view", 2},
      {"--light 50,20,3 --view 60,90", "--light", 2},
      {"--light 200,20 --view 60,90", "--light", 1},
  };
  for (const auto& b : bad) {
    EXPECT_EQ(run_cli("render --model takagi " + b.args + " --out " + path("b.exr") + " --png " +
                          path("b.png"),
                      dir_.string(), &err),
              b.code)
        << b.args;
    EXPECT_NE(err.find(b.message), std::string::npos) << err;
  }
  // Missing directory for one output: neither file appears.
  EXPECT_EQ(run_cli(base + "--light 50,20 --view 60,90 --out " + path("c.exr") + " --png " +
                        path("nowhere/c.png"),
                    dir_.string(), &err),
            1);
  EXPECT_NE(err.find("does not exist"), std::string::npos) << err;
  EXPECT_EQ(run_cli(base + "--light 50,20 --view 60,90 --out " + path("nowhere/c.exr"),
                    dir_.string(), &err),
            1);
  EXPECT_TRUE(listing().empty());
}

// The checks every front end makes around a render (the command line and the Python module
// call the same ones): directions from +y within [0, 180], a background a float holds, the
// work limits, and pixels that are finite numbers.
TEST(RenderChecks, RefuseWhatCannotBeRenderedOrWritten) {
  const auto refusal = [](auto&& call) {
    try {
      call();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(refusal([] { user_world_direction("light", 200, 0); }),
            "light: theta is measured from the +y axis and must be in [0, 180] degrees, got 200");
  EXPECT_EQ(refusal([] { user_world_direction("view", 180, 0); }), "");
  EXPECT_EQ(refusal([] {
              user_background("background", {0.0, 1e31, 0.0});
            }),
            "background: a linear value in [0, 1e+30], got 1e+31");
  EXPECT_EQ(refusal([] {
              user_background("background", {0.5, 0.5});
            }),
            "background: expected one value or three (r, g, b), got 2");
  EXPECT_EQ(user_background("background", {0.25})[2], 0.25f);
  RenderOptions o;
  o.width = o.height = 16384;
  o.samples = 2;
  EXPECT_EQ(
      refusal([&] { check_render_work(1, o); }),
      "this render asks for 1.07e+09 ray samples and 6.75 GiB of images (limits: 2e+09 samples, "
      "4 GiB)");
  o.width = o.height = 4096;
  EXPECT_EQ(refusal([&] { check_render_work(1, o); }), "");
  EXPECT_NE(refusal([&] { check_render_work(64, o); }), "");
  // ks c = 1e300 is within the parameter ranges; its pixels are beyond a 32-bit float, which
  // the render refuses where it makes them, naming the term.
  EXPECT_NE(refusal([] {
              render(params_from_assignments(Lobe::kTakagi, {"ks=1e300"}), Scene{},
                     world_direction(60, 0), world_direction(50, 90), RenderOptions{});
            }).find("more than a 32-bit float holds"),
            std::string::npos);
  RgbImage with_inf(2, 2);
  with_inf.at(1, 1)[0] = std::numeric_limits<float>::infinity();
  EXPECT_NE(refusal([&] { require_finite_pixels(with_inf); }).find("pixel values are not finite"),
            std::string::npos);
  EXPECT_EQ(refusal([] {
              require_finite_pixels(render_cylinder(takagi(0.3, 0.6, 1), 50, 20, 60, 90).image);
            }),
            "");
}

// A render asks RenderOptions::interrupted as it goes (every few thousand ray samples) and
// stops, throwing Interrupted, at the first true; unasked it renders the same image.
TEST(RenderChecks, ARenderStopsWhenAsked) {
  RenderOptions o;
  o.width = o.height = 128;
  o.samples = 4;  // 262144 ray samples
  int asked = 0;
  o.interrupted = [&] { return ++asked == 5; };
  const ModelParams p = takagi(0.3, 0.6, 1);
  EXPECT_THROW(render(p, Scene{}, world_direction(50, 20), world_direction(60, 90), o),
               Interrupted);
  EXPECT_EQ(asked, 5);
  asked = 0;
  o.interrupted = [&] { return ++asked < 0; };
  const Render asked_along =
      render(p, Scene{}, world_direction(50, 20), world_direction(60, 90), o);
  EXPECT_GE(asked, 16);
  o.interrupted = nullptr;
  const Render plain = render(p, Scene{}, world_direction(50, 20), world_direction(60, 90), o);
  EXPECT_EQ(asked_along.image.pixels, plain.image.pixels);
}

// CIEDE2000 against the published test pairs of Sharma, Wu and Dalal (2005), table 1 (pairs
// 1, 2, 3, 7 and 17), to the four decimals given there; it is symmetric and 0 for one colour.
TEST(ImageCompare, Ciede2000MatchesSharmasTestPairs) {
  struct Pair {
    std::array<double, 3> a, b;
    double expected;
  };
  const Pair pairs[] = {
      {{50.0, 2.6772, -79.7751}, {50.0, 0.0, -82.7485}, 2.0425},
      {{50.0, 3.1571, -77.2803}, {50.0, 0.0, -82.7485}, 2.8615},
      {{50.0, 2.8361, -74.0200}, {50.0, 0.0, -82.7485}, 3.4412},
      {{50.0, 0.0, 0.0}, {50.0, -1.0, 2.0}, 2.3669},
      {{50.0, 2.5, 0.0}, {73.0, 25.0, -18.0}, 27.1492},
  };
  for (const Pair& p : pairs) {
    EXPECT_NEAR(ciede2000(p.a, p.b), p.expected, 5e-5);
    EXPECT_NEAR(ciede2000(p.b, p.a), p.expected, 5e-5);
  }
  EXPECT_EQ(ciede2000({40.0, 10.0, -5.0}, {40.0, 10.0, -5.0}), 0.0);
  // White and black of sRGB.
  const std::array<double, 3> white = linear_srgb_to_lab(1.0, 1.0, 1.0);
  EXPECT_NEAR(white[0], 100.0, 1e-3);
  EXPECT_NEAR(white[1], 0.0, 1e-3);
  EXPECT_NEAR(white[2], 0.0, 1e-3);
  EXPECT_NEAR(linear_srgb_to_lab(0.0, 0.0, 0.0)[0], 0.0, 1e-9);
}

// A render compared with itself differs nowhere; a render twice as bright differs by 100 %
// in luminance at every lit pixel and visibly in colour.
TEST(ImageCompare, RendersDifferByWhatChanged) {
  const ModelParams p =
      params_from_assignments(Lobe::kTakagi, {"a=0.2", "b=0.5", "c=1", "ks=0.5", "kd=0.2"});
  RenderOptions o;
  o.width = o.height = 48;
  const Vec3<double> light = world_direction(60, 0), view = world_direction(50, 90);
  const Render a = render(p, Scene{}, light, view, o);
  const ImageDifference same = compare_renders(a, a, 1.0);
  EXPECT_GT(same.lit_pixels, 100u);
  EXPECT_EQ(same.luminance_error_p99, 0.0);
  EXPECT_EQ(same.delta_e_p99, 0.0);
  Render b = a;
  for (float& v : b.image.pixels) v *= 2.0f;
  const ImageDifference twice = compare_renders(a, b, 4.0);
  EXPECT_NEAR(twice.luminance_error_mean, 1.0, 1e-5);
  EXPECT_GT(twice.delta_e_mean, 5.0);
  RenderOptions small = o;
  small.width = 24;
  EXPECT_THROW(compare_renders(a, render(p, Scene{}, light, view, small), 1.0), Error);
}

// A pixel is a 32-bit float: a model whose radiance is beyond one (ks = 1e300, inside the
// ranges of docs/models.md) is refused by render() naming the term, not stored as infinity.
TEST(Shading, APixelBeyondAFloatIsRefusedNamingTheTerm) {
  ModelParams p = ModelParams::defaults(Lobe::kTakagi);
  p.ks[0] = 1e300;
  Scene scene;
  RenderOptions o;
  o.width = o.height = 16;
  std::string message;
  try {
    render(p, scene, world_direction(60, 0), world_direction(50, 90), o);
  } catch (const Error& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("the render's pixel ("), std::string::npos) << message;
  EXPECT_NE(message.find("more than a 32-bit float holds"), std::string::npos) << message;
  EXPECT_NE(message.find("ks times c (1e+300 x 1) is too large"), std::string::npos) << message;
}

}  // namespace
}  // namespace anisofit

namespace anisofit {
namespace {

// A renderer's material is rendered as its own BRDF: each pixel centre holds
// microfacet_brdf(L, V) cos theta_i in the hit's brushing frame (psi turning the GGX tangent),
// RGB channels apart, 0 where the light or the eye is below the surface and on the background.
TEST(MaterialRender, EachPixelIsTheMaterialsBrdfTimesCosine) {
  MicrofacetMaterial m;
  m.alpha_u = 0.12, m.alpha_v = 0.35, m.psi = 0.4, m.channels = 3;
  m.ks = {0.9, 0.6, 0.3}, m.kd = {0.05, 0.1, 0.02};
  RenderOptions options;
  options.width = options.height = 48;
  for (const SceneKind kind : {SceneKind::kSphere, SceneKind::kCylinder, SceneKind::kDisk}) {
    const Scene scene{kind, 0.7};
    const Vec3<double> light = world_direction(50, 20), view = world_direction(35, 200);
    const Render r = render(m, scene, light, view, options);
    ASSERT_TRUE(r.material.has_value());
    int lit = 0;
    for (int y = 0; y < r.height(); ++y) {
      for (int x = 0; x < r.width(); ++x) {
        SurfaceHit hit;
        const bool seen =
            intersect(scene, r.camera.ray_origin(x + 0.5, y + 0.5), r.camera.ray_direction(), &hit);
        EXPECT_EQ(seen, r.face[r.index(x, y)] != Face::kBackground);
        std::array<double, kMaxChannels> want{0.0, 0.0, 0.0};
        if (seen) {
          const Vec3<double> l(light.dot(hit.u), light.dot(hit.v), light.dot(hit.w));
          const Vec3<double> v(view.dot(hit.u), view.dot(hit.v), view.dot(hit.w));
          if (l.z() > 0.0 && v.z() > 0.0) {
            want = microfacet_brdf(m, l, v);
            for (double& c : want) c *= l.z();
            ++lit;
          }
        }
        for (int ch = 0; ch < 3; ++ch) {
          EXPECT_NEAR(r.image.at(x, y)[ch], want[ch], 1e-6 * (1.0 + want[ch]));
        }
      }
    }
    EXPECT_GT(lit, 100) << scene_name(kind);
  }
}

// A view traced once and rendered under a model or a material gives the same image and
// buffers, bit for bit, as render() tracing its own rays: for every scene, 1 to 3 samples a
// side, a background and an ambient term; and a traced view is not rendered at another size.
TEST(TracedView, RendersBitForBitAsTracingEachTime) {
  ModelParams model = takagi(0.1, 0.35, 1.0);
  model.psi = 0.3;
  model.ka = {0.01, 0.01, 0.01};
  MicrofacetMaterial m;
  m.alpha_u = 0.12, m.alpha_v = 0.35, m.psi = 0.4, m.channels = 3;
  m.ks = {0.9, 0.6, 0.3}, m.kd = {0.05, 0.1, 0.02};
  const auto same = [](const Render& a, const Render& b) {
    ASSERT_EQ(a.image.pixels.size(), b.image.pixels.size());
    EXPECT_EQ(0, std::memcmp(a.image.pixels.data(), b.image.pixels.data(),
                             a.image.pixels.size() * sizeof(float)));
    EXPECT_EQ(a.face, b.face);
    EXPECT_EQ(0, std::memcmp(a.theta.data(), b.theta.data(), a.theta.size() * sizeof(double)));
    EXPECT_EQ(a.lobe, b.lobe);
    EXPECT_EQ(a.camera.centre, b.camera.centre);
  };
  for (const SceneKind kind : {SceneKind::kSphere, SceneKind::kCylinder, SceneKind::kDisk}) {
    for (int samples = 1; samples <= 3; ++samples) {
      SCOPED_TRACE(std::string(scene_name(kind)) + ", " + std::to_string(samples) + " samples");
      RenderOptions options;
      options.width = 40, options.height = 32, options.samples = samples;
      options.background = {0.2f, 0.1f, 0.05f};
      const Scene scene{kind, 0.7};
      const Vec3<double> light = world_direction(50, 20), view = world_direction(35, 200);
      const TracedView traced = trace_view(scene, light, view, options);
      same(render(model, traced, options), render(model, scene, light, view, options));
      same(render(m, traced, options), render(m, scene, light, view, options));
    }
  }
  RenderOptions options;
  options.width = options.height = 16;
  const TracedView traced = trace_view(Scene{SceneKind::kSphere, 1.0}, world_direction(30, 0),
                                       world_direction(10, 0), options);
  options.width = 17;
  EXPECT_THROW(render(model, traced, options), Error);
}

// With no specular term the material is Lambert's: its render equals the model lambert's
// (kd cos theta_i) pixel for pixel, so the two shading paths share geometry and units.
TEST(MaterialRender, ADiffuseMaterialRendersAsTheLambertModel) {
  MicrofacetMaterial m;
  m.ks = {0.0, 0.0, 0.0}, m.kd = {0.3, 0.3, 0.3};
  ModelParams lambert = takagi(0.3, 0.6, 1);
  lambert.ks = {0.0, 0.0, 0.0}, lambert.kd = {0.3, 0.3, 0.3};
  RenderOptions options;
  options.width = options.height = 40;
  options.samples = 2;
  const Vec3<double> light = world_direction(40, 10), view = world_direction(20, 100);
  const Render a = render(m, Scene{}, light, view, options);
  const Render b = render(lambert, Scene{}, light, view, options);
  ASSERT_EQ(a.image.pixels.size(), b.image.pixels.size());
  for (std::size_t i = 0; i < a.image.pixels.size(); ++i) {
    EXPECT_NEAR(a.image.pixels[i], b.image.pixels[i], 1e-6);
  }
  MicrofacetMaterial bad = m;
  bad.alpha_u = 0.0;
  EXPECT_THROW(render(bad, Scene{}, light, view, options), Error);
}

}  // namespace
}  // namespace anisofit
