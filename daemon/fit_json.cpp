#include "daemon/fit_json.hpp"

#include <cmath>
#include <limits>

#include "protocol/server_message.hpp"

namespace windlog::daemon {
namespace {

using json = nlohmann::json;
using protocol::finite_or_null;

json flag_json(const std::optional<bool>& v) {
  return v ? json(*v) : json(nullptr);
}

}  // namespace

store::FitPriorValues prior_values(const wind::FitPrior& prior) {
  store::FitPriorValues v;
  v.source = prior.source;
  v.sequential = prior.sequential;
  // sd_ln() is infinite where the prior leaves a parameter free; stored as NULL like the centre.
  auto width = [&](int i) {
    const double sd = prior.sd_ln(i);
    return std::isfinite(sd) ? sd : std::numeric_limits<double>::quiet_NaN();
  };
  v.alpha = prior.centre(wind::kPriorAlpha);
  v.gamma = prior.centre(wind::kPriorGamma);
  v.fm = prior.centre(wind::kPriorFm);
  v.gm = prior.centre(wind::kPriorGm);
  v.alpha_sd_ln = width(wind::kPriorAlpha);
  v.gamma_sd_ln = width(wind::kPriorGamma);
  v.fm_sd_ln = width(wind::kPriorFm);
  v.gm_sd_ln = width(wind::kPriorGm);
  return v;
}

store::FitIdentified identified_values(const std::array<bool, wind::kPriorDims>& identified) {
  return {identified[wind::kPriorAlpha], identified[wind::kPriorGamma], identified[wind::kPriorFm],
          identified[wind::kPriorGm]};
}

json prior_json(const store::FitPriorValues& p) {
  return json{{"source", p.source},
              {"sequential", p.sequential},
              {"centre",
               {{"alpha", finite_or_null(p.alpha)},
                {"gamma", finite_or_null(p.gamma)},
                {"fm", finite_or_null(p.fm)},
                {"gm", finite_or_null(p.gm)}}},
              {"sd_ln",
               {{"alpha", finite_or_null(p.alpha_sd_ln)},
                {"gamma", finite_or_null(p.gamma_sd_ln)},
                {"fm", finite_or_null(p.fm_sd_ln)},
                {"gm", finite_or_null(p.gm_sd_ln)}}}};
}

json identified_json(const store::FitIdentified& i) {
  return json{{"alpha", flag_json(i.alpha)},
              {"gamma", flag_json(i.gamma)},
              {"fm", flag_json(i.fm)},
              {"gm", flag_json(i.gm)}};
}

}  // namespace windlog::daemon
