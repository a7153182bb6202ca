// The reference cell, loaded once for the planner tests (a failure to load is a test failure).
#pragma once

#include <gtest/gtest.h>

#include "vigil/cell/cell_model.hpp"

namespace vigil::planner::testing {

inline const cell::CellModel& reference_cell() {
  static const cell::CellModel c = [] {
    auto r = cell::load_cell(cell::reference_cell_dir());
    if (!r) {
      ADD_FAILURE() << r.error().message;
      return cell::CellModel{};
    }
    return std::move(r).value();
  }();
  return c;
}

}  // namespace vigil::planner::testing
