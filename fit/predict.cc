// predict() of fit/problem.h: the model's intensities at every sample.
#include <cmath>

#include "brdf/family.h"
#include "brdf/model.h"
#include "fit/problem.h"

namespace anisofit {

std::array<std::vector<double>, kMaxChannels> predict(const Dataset& data, FamilyMember model,
                                                      const ModelParams& params) {
  std::array<std::vector<double>, kMaxChannels> out;
  const int channels = data.channels;
  for (int c = 0; c < channels; ++c) out[c].resize(data.size());
  ModelParams p = params;
  p.channels = channels;
  p = member_params(model, p);
  const std::vector<double> x = p.full_vector();
  const bool has_lobe = member_has_lobe(model);
  const double cp = std::cos(p.psi), sp = std::sin(p.psi);
  for (std::size_t i = 0; i < data.size(); ++i) {
    const double lobe = has_lobe ? lobe_value(p.lobe, data.light(i), data.view(i), data.half(i),
                                              p.s1, p.s2, p.s3, cp, sp)
                                 : 0.0;
    const double cos_i = diffuse_cosine(data.lz[i]);
    for (int c = 0; c < channels; ++c)
      out[c][i] = channel_intensity(x.data(), channels, c, cos_i, lobe);
  }
  return out;
}

}  // namespace anisofit
