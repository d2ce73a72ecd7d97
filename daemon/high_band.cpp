#include "daemon/high_band.hpp"

#include <algorithm>
#include <vector>

#include "daemon/log.hpp"

namespace windlog::daemon {

namespace {
constexpr std::size_t kChunkSteps = 16;  // generated per lock round trip
}

bool HighBand::valid_model(const wind::SpectrumModel& m) {
  return m.mean_speed_ms > 0 && m.height_m > 0 && m.ustar_ms > 0;
}

// The coherence models' embeddings never need clipping (docs/synthesis.md); if one ever does,
// the field's coherence is not exactly the model's, and that must be visible.
void HighBand::warn_if_clipped(const wind::StreamGenerator& gen, std::size_t before) {
  const wind::EmbeddingStats& s = gen.embedding_stats();
  if (s.clipped > before) {
    log::warning("field",
                 "coherence embedding: {} negative eigenvalues clipped to 0 (most negative {:.3g} "
                 "of the mean) in {} rows so far: the field's coherence departs from the model",
                 s.clipped - before, s.min_eigenvalue, s.rows);
  }
}

Expected<std::unique_ptr<HighBand>, std::string> HighBand::start(
    const wind::StreamGenerator::Config& config, const wind::SpectrumModel& u_model,
    const wind::SpectrumModel& v_model, std::size_t ahead_steps) {
  auto gen = wind::StreamGenerator::create(config, u_model, v_model);
  if (!gen) return unexpected("stream generator: " + gen.error().message);
  warn_if_clipped(*gen, 0);
  std::unique_ptr<HighBand> hb(
      new HighBand(std::move(*gen), std::max<std::size_t>(ahead_steps, 1)));
  hb->worker_ = std::thread([p = hb.get()] { p->run(); });
  std::unique_lock lock(hb->mutex_);
  hb->wake_reader_.wait(lock, [&] { return hb->u_.size() >= hb->ahead_steps_ * hb->points_; });
  return hb;
}

HighBand::HighBand(wind::StreamGenerator gen, std::size_t ahead_steps)
    : gen_(std::move(gen)), points_(gen_.config().points), ahead_steps_(ahead_steps) {}

HighBand::~HighBand() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_worker_.notify_all();
  if (worker_.joinable()) worker_.join();
}

void HighBand::run() {
  std::vector<float> u(kChunkSteps * points_), v(kChunkSteps * points_);
  for (;;) {
    std::optional<Swap> swap;
    {
      std::unique_lock lock(mutex_);
      wake_worker_.wait(lock, [&] { return stop_ || swap_ || u_.size() < ahead_steps_ * points_; });
      if (stop_) return;
      swap.swap(swap_);
    }
    if (swap) {
      const std::size_t clipped = gen_.embedding_stats().clipped;
      auto r = gen_.set_models(swap->u, swap->v, swap->crossfade_s);
      if (!r) log::error("field", "model swap refused by the generator: {}", r.error().message);
      warn_if_clipped(gen_, clipped);
    }
    auto r = gen_.next(kChunkSteps, u, v);
    if (!r) {
      log::error("field", "stream generator failed: {}", r.error().message);
      std::fill(u.begin(), u.end(), 0.0f);
      std::fill(v.begin(), v.end(), 0.0f);
    }
    {
      std::lock_guard lock(mutex_);
      u_.insert(u_.end(), u.begin(), u.end());
      v_.insert(v_.end(), v.begin(), v.end());
    }
    wake_reader_.notify_all();
  }
}

void HighBand::take(std::size_t n, std::span<float> u, std::span<float> v) {
  const std::size_t values = n * points_;
  std::unique_lock lock(mutex_);
  std::size_t done = 0;
  while (done < values) {
    wake_reader_.wait(lock, [&] { return !u_.empty(); });
    const std::size_t k = std::min(values - done, u_.size());
    std::copy_n(u_.begin(), k, u.begin() + static_cast<std::ptrdiff_t>(done));
    std::copy_n(v_.begin(), k, v.begin() + static_cast<std::ptrdiff_t>(done));
    u_.erase(u_.begin(), u_.begin() + static_cast<std::ptrdiff_t>(k));
    v_.erase(v_.begin(), v_.begin() + static_cast<std::ptrdiff_t>(k));
    done += k;
    wake_worker_.notify_one();
  }
}

void HighBand::set_models(const wind::SpectrumModel& u, const wind::SpectrumModel& v,
                          double crossfade_s) {
  {
    std::lock_guard lock(mutex_);
    swap_ = Swap{u, v, crossfade_s};
  }
  wake_worker_.notify_one();
}

}  // namespace windlog::daemon
