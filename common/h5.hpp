// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A small RAII layer over the HDF5 C library.
// - Writer writes into "<final>.partial-<pid>" and renames it to <final> only in
//   commit(), after writing the completion attribute as the very last step:
//   a run that dies never leaves a file that looks complete.
// - Reader refuses a file without the completion attribute.
// - Every numeric dataset and attribute can carry its unit as an attribute "unit".
// - Written for clients nobody here wrote (h5py, xarray, h5dump, ParaView): strings are
//   variable-length UTF-8, integers 64-bit integers, booleans the enum {FALSE, TRUE} h5py
//   reads as numpy.bool_, and axes are HDF5 dimension scales (hdf5_hl H5DS).
#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/scratch.hpp"

namespace ws::h5 {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
/// The file was not finished by its writer (or is not a wetshear file).
class IncompleteFile : public Error {
 public:
  using Error::Error;
};
/// A dataset failed its Fletcher32 checksum or could not be read: the file is damaged.
/// An input problem like IncompleteFile (exit 2).
class CorruptFile : public IncompleteFile {
 public:
  using IncompleteFile::IncompleteFile;
};

/// Name of the attribute written last by Writer::commit().
inline constexpr const char* kCompleteAttr = "wetshear_complete";

/// Owns one hid_t and closes it with the matching H5*close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer, const std::string& what);
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = H5I_INVALID_HID; }
  Handle& operator=(Handle&& o) noexcept;
  ~Handle() { reset(); }
  hid_t get() const { return id_; }
  void reset();
  /// Close now and return the library's status (reset() ignores it).
  herr_t close();

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

/// A group (or the file's root group) to write into or read from.
class Group {
 public:
  explicit Group(Handle h) : h_(std::move(h)) {}
  hid_t id() const { return h_.get(); }

  Group create_group(const std::string& name);
  Group open_group(const std::string& name) const;
  bool has(const std::string& name) const;           ///< child link exists
  bool has_attr(const std::string& name) const;

  // Attributes. A unit, when given, is stored as a second attribute "<name>_unit".
  void attr(const std::string& name, double value, const std::string& unit = "");
  void attr(const std::string& name, long long value, const std::string& unit = "");
  void attr(const std::string& name, const std::string& value);
  void attr(const std::string& name, const char* value) { attr(name, std::string(value)); }
  void attr(const std::string& name, bool value);  ///< enum {FALSE = 0, TRUE = 1} on int8 (h5py: bool)
  double attr_real(const std::string& name) const;
  long long attr_int(const std::string& name) const;  ///< integer or boolean attribute
  bool attr_bool(const std::string& name) const;       ///< boolean (or integer: != 0)
  std::string attr_string(const std::string& name) const;  ///< variable- or fixed-length string
  std::vector<std::string> attr_names() const;

  // Datasets of doubles (row-major, dims given) or 64-bit integers, with a "unit" attribute.
  void write_nd(const std::string& name, std::span<const double> data, const std::vector<std::size_t>& dims,
                const std::string& unit, const std::string& description = "");
  void write(const std::string& name, std::span<const double> data, const std::string& unit,
             const std::string& description = "") {
    write_nd(name, data, {data.size()}, unit, description);
  }
  void write_int(const std::string& name, std::span<const std::int64_t> data, const std::vector<std::size_t>& dims,
                 const std::string& description = "");
  std::vector<double> read(const std::string& name, std::vector<std::size_t>* dims = nullptr) const;
  std::vector<std::int64_t> read_int(const std::string& name, std::vector<std::size_t>* dims = nullptr) const;
  std::string dataset_unit(const std::string& name) const;
  std::vector<std::string> dataset_names() const;  ///< child datasets, in name order

  /// Dimension scales (HDF5 H5DS): make each dataset named in `axes` a scale (its NAME the
  /// dataset name) and attach axis d to dimension d of every other dataset of this group
  /// whose rank is axes.size() and whose extent along every d is that axis's length.
  /// E.g. {"r", "z"} in /fields, {"t"} in /timeseries. Attachments made before are
  /// replaced (so this also repairs a group copied from another file with H5Ocopy).
  void attach_scales(const std::vector<std::string>& axes);
  /// Names of the dimension scales attached to dimension `dim` of dataset `name`.
  std::vector<std::string> attached_scales(const std::string& name, unsigned dim) const;

 private:
  Handle h_;
};

/// Atomic writer: data goes to a temporary file renamed into place by commit().
class Writer {
 public:
  explicit Writer(std::filesystem::path final_path);
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  ~Writer();  ///< without commit(): the temporary file is removed
  Group& root() { return *root_; }
  const std::filesystem::path& temporary_path() const { return tmp_; }
  const std::filesystem::path& final_path() const { return final_; }
  /// Write the completion attribute, flush, close and rename into place.
  void commit();
  /// commit() without the rename: the complete file stays at temporary_path(), for a
  /// FileGroup (common/files.hpp) that renames several files together. The destructor
  /// still removes it unless it was moved away.
  void stage();

 private:
  std::filesystem::path final_, tmp_;
  ScratchPath scratch_;  // tmp_, for ws::exit_now()
  Handle file_;
  std::unique_ptr<Group> root_;
  bool committed_ = false;
  bool staged_ = false;
};

/// Reader of complete files only.
class Reader {
 public:
  explicit Reader(const std::filesystem::path& path);
  const Group& root() const { return *root_; }

 private:
  Handle file_;
  std::unique_ptr<Group> root_;
};

}  // namespace ws::h5
