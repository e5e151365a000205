// kincal (private): the rows of a model's chain as the model files and parameter tables show
// them, and whether a row still reads as the DH, MDH or Hayati row it was read as.
//
//   for (const ChainRow& row : detail::chainRows(model)) {
//     if (detail::readsAsConvention(model, row)) ...;   // write it as {dh: ...}
//   }
#pragma once

#include <vector>

#include "kincal/model/kinematic_model.hpp"

namespace kincal::detail {

/// One transform of a DH-like row, in the order the row applies them.
struct RowSlot {
  Motion motion;
  Axis axis;
  const char* parameter;  ///< "theta", "d", "a", "alpha", "beta"
};

/// The transforms a row of `convention` expands to (DH: Rz(theta) Tz(d) Tx(a) Rx(alpha); MDH:
/// Rx(alpha) Tx(a) Rz(theta) Tz(d); Hayati: Rz(theta) Tx(a) Rx(alpha) Ry(beta)); empty for an
/// elementary row.
const std::vector<RowSlot>& rowSlots(RowConvention convention);

/// "dh", "mdh", "hayati" or "elementary": the convention's key in model files and tables.
const char* rowConventionKey(RowConvention convention);

/// The rows of the model: its own when they cover the chain in order, else runs of transforms
/// whose parameter names share a prefix ("tool" of "tool.x"), as elementary rows.
std::vector<ChainRow> chainRows(const KinematicModel& model);

/// True when the row's transforms are exactly what its convention writes (motions, axes,
/// parameter names "<row>.theta", at most one joint, on theta or d), so that writing it in
/// that convention and reading it back gives the same transforms.
bool readsAsConvention(const KinematicModel& model, const ChainRow& row);

}  // namespace kincal::detail
