#pragma once
/// @file
/// A number for a JSON output: the value when finite, null otherwise (JSON has no NaN or
/// infinity). One definition for every writer (outputs, monitors, geometry, worst-case, Monte
/// Carlo, soak).

#include <cmath>

#include <nlohmann/json.hpp>

namespace shoal::io {

template <typename Json = nlohmann::json>
Json JsonNumber(double value) {
  return std::isfinite(value) ? Json(value) : Json(nullptr);
}

}  // namespace shoal::io
