// A latency histogram as a report's JSON object, in microseconds (controller report, link section).
#pragma once

#include <nlohmann/json.hpp>

#include "vigil/core/histogram.hpp"

namespace vigil::sim {

inline nlohmann::json percentiles_us(const LatencyHistogram& h) {
  auto us = [](std::int64_t ns) { return static_cast<double>(ns) * 1e-3; };
  return {{"count", h.count()},
          {"p50", us(h.percentile_ns(0.50))},
          {"p99", us(h.percentile_ns(0.99))},
          {"p999", us(h.percentile_ns(0.999))},
          {"max", us(h.max_ns())},
          {"mean", h.mean_ns() * 1e-3}};
}

}  // namespace vigil::sim
