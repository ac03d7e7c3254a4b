#pragma once
// A table of a file format declared once: one Column per dataset (its path, type, trailing
// shape, and how a row gives and takes its values). write_table, read_table and
// table_layout all walk the same declaration, so a dataset cannot be written under one
// name and read under another, and the schema test (tests/io) compares the layout with
// data/schema/*.md.
//
// A Row is one record of the table (a shear step, an event, a family sample, ...); every
// dataset of the table has one entry per row along its first axis, and `width` values per
// row (1 for a column, N·2 for positions [R, N, 2]).
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "io/h5.hpp"

namespace msfam::io {

enum class ColumnType { Float64, Int64, UInt8 };

template <class Row>
struct Column {
  std::string dataset;  ///< path of the dataset, e.g. "/steps/gamma"
  ColumnType type = ColumnType::Float64;
  Dims trailing;        ///< shape of one row's values ({} for a scalar, {N, 2} for positions)
  /// Write the row's values (width() of them) to `out`.
  std::function<void(const Row&, double* out)> get_float;
  std::function<void(Row&, const double* in)> set_float;
  std::function<void(const Row&, std::int64_t* out)> get_int;
  std::function<void(Row&, const std::int64_t* in)> set_int;
  /// Absent in files older than the dataset: read leaves the rows as they are.
  bool optional = false;

  [[nodiscard]] std::size_t width() const {
    std::size_t w = 1;
    for (const hsize_t d : trailing) w *= static_cast<std::size_t>(d);
    return w;
  }
};

/// A double column: `get(row)` returns the value, `set(row, value)` stores it.
template <class Row, class Get, class Set>
Column<Row> float_column(std::string dataset, Get get, Set set, bool optional = false) {
  Column<Row> c;
  c.dataset = std::move(dataset);
  c.type = ColumnType::Float64;
  c.get_float = [get](const Row& r, double* out) { *out = static_cast<double>(get(r)); };
  c.set_float = [set](Row& r, const double* in) { set(r, *in); };
  c.optional = optional;
  return c;
}

/// An int64 column (integers, flags and enums stored as int64).
template <class Row, class Get, class Set>
Column<Row> int_column(std::string dataset, Get get, Set set, bool optional = false) {
  Column<Row> c;
  c.dataset = std::move(dataset);
  c.type = ColumnType::Int64;
  c.get_int = [get](const Row& r, std::int64_t* out) { *out = static_cast<std::int64_t>(get(r)); };
  c.set_int = [set](Row& r, const std::int64_t* in) { set(r, *in); };
  c.optional = optional;
  return c;
}

/// A uint8 column (flags stored as 0/1 bytes).
template <class Row, class Get, class Set>
Column<Row> flag_column(std::string dataset, Get get, Set set) {
  Column<Row> c = int_column<Row>(std::move(dataset), get, set);
  c.type = ColumnType::UInt8;
  return c;
}

/// A block of doubles per row (`trailing` shape): get(row, out) / set(row, in) move width values.
template <class Row, class Get, class Set>
Column<Row> float_block(std::string dataset, Dims trailing, Get get, Set set) {
  Column<Row> c;
  c.dataset = std::move(dataset);
  c.type = ColumnType::Float64;
  c.trailing = std::move(trailing);
  c.get_float = get;
  c.set_float = set;
  return c;
}
/// A block of int64 per row.
template <class Row, class Get, class Set>
Column<Row> int_block(std::string dataset, Dims trailing, Get get, Set set) {
  Column<Row> c;
  c.dataset = std::move(dataset);
  c.type = ColumnType::Int64;
  c.trailing = std::move(trailing);
  c.get_int = get;
  c.set_int = set;
  return c;
}

template <class Row>
using Table = std::vector<Column<Row>>;

/// One dataset of a format as the schema documents it: path and type.
struct DatasetLayout {
  std::string dataset;
  ColumnType type;
};
/// The type word of data/schema/*.md: double, int64, uint8.
inline const char* type_word(ColumnType t) {
  return t == ColumnType::Float64 ? "double" : t == ColumnType::Int64 ? "int64" : "uint8";
}

/// CSR offsets of a ragged table: {0, n_0, n_0 + n_1, ...} from the row counts.
inline std::vector<std::int64_t> offsets_of(const std::vector<std::size_t>& counts) {
  std::vector<std::int64_t> off{0};
  for (const std::size_t n : counts) off.push_back(off.back() + static_cast<std::int64_t>(n));
  return off;
}

template <class Row>
std::vector<DatasetLayout> table_layout(const Table<Row>& table) {
  std::vector<DatasetLayout> out;
  for (const auto& c : table) out.push_back({c.dataset, c.type});
  return out;
}

/// Writes every column of `table` for `rows`, in declaration order: dataset shape
/// [rows.size(), trailing...].
template <class Row>
void write_table(H5Writer& out, const Table<Row>& table, const std::vector<Row>& rows) {
  for (const auto& c : table) {
    const std::size_t w = c.width();
    Dims dims{static_cast<hsize_t>(rows.size())};
    dims.insert(dims.end(), c.trailing.begin(), c.trailing.end());
    if (c.type == ColumnType::Float64) {
      std::vector<double> v(rows.size() * w);
      for (std::size_t r = 0; r < rows.size(); ++r) c.get_float(rows[r], v.data() + r * w);
      out.write(c.dataset, v, c.trailing.empty() ? Dims{} : dims);
    } else {
      std::vector<std::int64_t> v(rows.size() * w);
      for (std::size_t r = 0; r < rows.size(); ++r) c.get_int(rows[r], v.data() + r * w);
      if (c.type == ColumnType::Int64) {
        out.write(c.dataset, v, c.trailing.empty() ? Dims{} : dims);
      } else {
        const std::vector<std::uint8_t> bytes(v.begin(), v.end());
        out.write(c.dataset, bytes, c.trailing.empty() ? Dims{} : dims);
      }
    }
  }
}

/// Reads the table back into `rows` (resized to the length of the first column): every
/// column must have that length and its trailing shape (InputError otherwise); optional
/// columns absent from the file leave the rows as they are.
template <class Row>
void read_table(const H5Reader& in, const Table<Row>& table, std::vector<Row>& rows) {
  bool sized = false;
  for (const auto& c : table) {
    if (c.optional && !in.exists(c.dataset)) continue;
    const std::size_t w = c.width();
    auto check = [&](const auto& a) {
      if (!sized) {
        if (a.dims.empty()) in.reject(c.dataset, "must have at least one dimension");
        rows.resize(static_cast<std::size_t>(a.dims.front()));
        sized = true;
      }
      Dims want{static_cast<hsize_t>(rows.size())};
      want.insert(want.end(), c.trailing.begin(), c.trailing.end());
      in.expect_dims(c.dataset, a, want);
    };
    if (c.type == ColumnType::Float64) {
      const auto a = in.read_double(c.dataset);
      check(a);
      for (std::size_t r = 0; r < rows.size(); ++r) c.set_float(rows[r], a.data.data() + r * w);
    } else if (c.type == ColumnType::Int64) {
      const auto a = in.read_int(c.dataset);
      check(a);
      for (std::size_t r = 0; r < rows.size(); ++r) c.set_int(rows[r], a.data.data() + r * w);
    } else {
      const auto a = in.read_uint8(c.dataset);
      check(a);
      const std::vector<std::int64_t> v(a.data.begin(), a.data.end());
      for (std::size_t r = 0; r < rows.size(); ++r) c.set_int(rows[r], v.data() + r * w);
    }
  }
}

}  // namespace msfam::io
