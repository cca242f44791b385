// The report's charts of many samples (report/density.h, report/figures.h): the grid's cells,
// the bins along an axis with their mean and spread, the grid drawn as an image; and the
// figures of a file, drawn one mark per sample up to kAggregateAbove samples and binned
// beyond, whose size then does not follow the number of samples.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "brdf/params.h"
#include "fit/selection.h"
#include "report/context.h"
#include "report/density.h"
#include "report/figures.h"
#include "samples/synthetic.h"

namespace anisofit {
namespace {

using report::Bin;
using report::Grid;

std::vector<unsigned char> decode_base64(const std::string& text) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    return c == '+' ? 62 : (c == '/' ? 63 : -1);
  };
  std::vector<unsigned char> out;
  int bits = 0, acc = 0;
  for (char c : text) {
    const int v = value(c);
    if (v < 0) continue;
    acc = (acc << 6) | v, bits += 6;
    if (bits >= 8) bits -= 8, out.push_back(static_cast<unsigned char>((acc >> bits) & 0xff));
  }
  return out;
}

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(Density, GridCellsAreRowsFromTheTopAndNothingOutside) {
  const Grid g{0.0, 10.0, 0.0, 5.0, 10, 5};
  EXPECT_EQ(g.cell(0.5, 4.5), 0);            // top left
  EXPECT_EQ(g.cell(9.5, 4.5), 9);            // top right
  EXPECT_EQ(g.cell(0.5, 0.5), 4 * 10);       // bottom left
  EXPECT_EQ(g.cell(10.0, 0.0), 4 * 10 + 9);  // the far corner belongs to the last cell
  EXPECT_EQ(g.cell(-0.1, 1.0), -1);
  EXPECT_EQ(g.cell(1.0, 5.1), -1);
  EXPECT_EQ(g.cell(std::nan(""), 1.0), -1);
}

TEST(Density, BinsHoldTheirMeansAndTenthToNinetiethPercentiles) {
  // Bin [0, 1): the values 1..10 at x = 0.5; bin [2, 3): one value; [1, 2) empty; x = 5 outside.
  std::vector<double> x, y;
  for (int v = 1; v <= 10; ++v) x.push_back(0.5), y.push_back(v);
  x.push_back(2.25), y.push_back(7.0);
  x.push_back(5.0), y.push_back(100.0);
  const std::vector<Bin> bins = report::bin_along_x(x, y, 0.0, 4.0, 4);
  ASSERT_EQ(bins.size(), 2u);
  EXPECT_EQ(bins[0].count, 10u);
  EXPECT_DOUBLE_EQ(bins[0].x, 0.5);
  EXPECT_DOUBLE_EQ(bins[0].mean, 5.5);
  EXPECT_DOUBLE_EQ(bins[0].low, 1.0);
  EXPECT_DOUBLE_EQ(bins[0].high, 9.0);
  EXPECT_EQ(bins[1].count, 1u);
  EXPECT_DOUBLE_EQ(bins[1].x, 2.25);
  EXPECT_DOUBLE_EQ(bins[1].mean, 7.0);
  EXPECT_DOUBLE_EQ(bins[1].low, 7.0);
  EXPECT_DOUBLE_EQ(bins[1].high, 7.0);
}

TEST(Density, GridImageHasAPixelPerCellTransparentWhereEmpty) {
  const Grid g{0.0, 3.0, 0.0, 2.0, 3, 2};
  const std::string uri = report::grid_png(g, [](int k) -> std::optional<svg::Colour> {
    if (k == 1) return std::nullopt;
    return svg::rgb(10 * k, 100, 200);
  });
  const std::string prefix = "data:image/png;base64,";
  ASSERT_EQ(uri.rfind(prefix, 0), 0u);
  const cv::Mat image =
      cv::imdecode(decode_base64(uri.substr(prefix.size())), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(image.cols, 3);
  ASSERT_EQ(image.rows, 2);
  ASSERT_EQ(image.channels(), 4);
  EXPECT_EQ(image.at<cv::Vec4b>(0, 1)[3], 0);     // empty cell
  const cv::Vec4b c = image.at<cv::Vec4b>(1, 2);  // cell 5: B, G, R, A
  EXPECT_EQ(c, cv::Vec4b(200, 100, 50, 255));
}

// One small fit, its charts drawn over synthetic files of several sizes.
class ManySamples : public ::testing::Test {
 protected:
  static ModelParams truth() {
    return params_from_assignments(Lobe::kTakagi, {"a=0.05", "b=0.2", "c=1", "ks=0.9"});
  }
  static Dataset samples(std::size_t n) {
    Design design;
    design.kind = DesignKind::kRandom;
    design.count = n;
    Noise noise;
    noise.relative = 0.01;
    return synthesize(truth(), design, noise, 3);
  }
  static void SetUpTestSuite() {
    fitted_on_ = new Dataset(samples(1500));
    CompareOptions compare;
    compare.folds = 0;
    compare.with_psi_free = false;
    compare.members = {FamilyMember::kTakagiIso, FamilyMember::kTakagi};
    sel_ = new Selection(compare_models(*fitted_on_, compare));
  }
  static void TearDownTestSuite() {
    delete sel_;
    delete fitted_on_;
  }
  // The five figures of the report over `data`, each as its .svg file.
  static std::vector<std::string> figures(const Dataset& data) {
    ReportInput in;
    in.data = &data;
    in.selection = sel_;
    in.data_path = "synthetic";
    const report::Context ctx(in);
    std::vector<std::string> out;
    for (const charts::Figure& f :
         {report::coverage_figure(ctx), report::residual_figure(ctx), report::region_figure(ctx),
          report::slice_figure(ctx, 0.0), report::slice_figure(ctx, 90.0)})
      out.push_back(charts::compose(f).document());
    return out;
  }
  static Dataset* fitted_on_;
  static Selection* sel_;
};

Dataset* ManySamples::fitted_on_ = nullptr;
Selection* ManySamples::sel_ = nullptr;

TEST_F(ManySamples, UpToTheThresholdEverySampleIsAMark) {
  const std::vector<std::string> f = figures(samples(report::kAggregateAbove));
  EXPECT_EQ(count_of(f[0], "<image"), 0u) << "coverage: dots, not an image";
  EXPECT_EQ(count_of(f[1], "<image"), 0u) << "residuals: dots, not an image";
  EXPECT_GT(count_of(f[3], "<title>measured: θi = "), 0u) << "slices: each sample's dot";
}

TEST_F(ManySamples, BeyondItTheSamplesAreBinned) {
  const std::vector<std::string> f = figures(samples(2 * report::kAggregateAbove));
  EXPECT_EQ(count_of(f[0], "<image"), 2u) << "coverage: one image a panel";
  EXPECT_EQ(count_of(f[1], "<image"), 2u) << "residuals: one image a candidate";
  EXPECT_EQ(count_of(f[3], "<title>measured: θi = "), 0u) << "slices: no dot per sample";
  EXPECT_GT(count_of(f[3], " measured at θo ≈ "), 0u) << "slices: the bins' means";
  EXPECT_EQ(count_of(f[1], "<title>grazing_same_side sample"), 0u);
  EXPECT_GT(count_of(f[1], "<title>grazing_same_side, "), 0u) << "cells of grazing samples";
}

// Ten times the samples, binned: a figure grows only while its fixed cells and bins fill (at
// most 90 bins of 2° a slice panel), far less than the tenfold of one mark (14 bytes or more)
// per sample.
TEST_F(ManySamples, BinnedFiguresDoNotGrowWithTheSamples) {
  const std::vector<std::string> small = figures(samples(20000));
  const std::vector<std::string> large = figures(samples(200000));
  for (std::size_t i = 0; i < small.size(); ++i)
    EXPECT_LT(large[i].size(), 1.5 * small[i].size()) << "figure " << i;
}

}  // namespace
}  // namespace anisofit
