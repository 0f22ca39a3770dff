// The via-point sequence of a say run and its .vpt stream (say_via_sequence.h).
#include "say_via_sequence.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "viaface/codex/via_point_extraction.h"
#include "viaface/codex/viapoint_encoder.h"
#include "viaface/codex/viapoint_stream.h"

namespace viaface::synth::detail {

void ViaSequence::Append(const codex::ViaPointArrays& via, double min_gap_s) {
  channels_ = via.channel_count();
  for (int i = 0; i < via.via_point_count(); ++i) {
    while (!times_.empty() && (i == 0 ? via.times[0] < times_.back() + min_gap_s : via.times[i] <= times_.back())) {
      times_.pop_back();
      values_.resize(values_.size() - channels_);
    }
    times_.push_back(via.times[i]);
    for (int c = 0; c < channels_; ++c) values_.push_back(via.positions(i, c));
  }
}

codex::ViaPointArrays ViaSequence::Window(double t0, double t1) {
  const auto lo = std::lower_bound(times_.begin(), times_.end(), t0 - 1e-9) - times_.begin();
  const auto hi = std::upper_bound(times_.begin(), times_.end(), t1 + 1e-9) - times_.begin();
  const long first = std::max<long>(0, lo - kViaMargin);
  const long last = std::min<long>(static_cast<long>(times_.size()), hi + kViaMargin);
  codex::ViaPointArrays via;
  via.times.assign(times_.begin() + first, times_.begin() + last);
  via.positions.resize(last - first, channels_);
  for (long i = first; i < last; ++i)
    for (int c = 0; c < channels_; ++c) via.positions(i - first, c) = values_[i * channels_ + c];
  if (!keep_all_ && first > 0) {
    times_.erase(times_.begin(), times_.begin() + first);
    values_.erase(values_.begin(), values_.begin() + first * channels_);
  }
  return via;
}

std::string EncodeSayViaPoints(const ViaSequence& log, const codex::Codex& codex, double fps, double duration_s) {
  const codex::CodexChannels& ch = codex.channels();
  codex::ViaPointStreamHeader header;
  header.basis = ch.basis;
  header.model_name = ch.model_name;
  header.model_fingerprint = ch.model_fingerprint;
  header.channel_names = ch.channel_names;
  header.start_time_s = 0.0;
  header.duration_s = duration_s;
  codex::ExtractionOptions extraction;
  extraction.error_bound = ch.error_bound_mm > 0 ? ch.error_bound_mm : 0.5;
  extraction.error.output_map = ch.output_map;
  header.quantiser_steps = codex::DefaultQuantiserSteps(extraction, codex.channel_count());

  std::vector<double> times;
  std::vector<int> rows;
  for (int octave = 2; octave <= 6; ++octave) {
    header.tick_rate_hz = fps * (1 << octave);
    times.clear();
    rows.clear();
    std::int64_t last_tick = -1;
    bool collided = false;
    for (std::size_t i = 0; i < log.times().size(); ++i) {
      const double t = std::clamp(log.times()[i], 0.0, duration_s);
      const auto tick = static_cast<std::int64_t>(std::llround(t * header.tick_rate_hz));
      if (tick <= last_tick) {
        collided = true;
        continue;
      }
      last_tick = tick;
      times.push_back(t);
      rows.push_back(static_cast<int>(i));
    }
    if (!collided) break;
  }
  codex::ViaPointArrays via;
  via.times = times;
  via.positions.resize(static_cast<Eigen::Index>(rows.size()), log.channels());
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (int c = 0; c < log.channels(); ++c) via.positions(r, c) = log.values()[rows[r] * log.channels() + c];
  const codex::ViaPointStream stream = codex::Quantise(via, header);
  const std::vector<std::uint8_t> bytes = codex::EncodeViaPointStream(stream);
  return std::string(bytes.begin(), bytes.end());
}

}  // namespace viaface::synth::detail
