// SPDX-License-Identifier: GPL-3.0-or-later
#include "common/h5.hpp"

#include <hdf5_hl.h>
#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <climits>
#include <cstring>

#include <fmt/format.h>

#include "common/error.hpp"
#include "common/files.hpp"

namespace ws::h5 {
namespace {

void check(herr_t status, const std::string& what) {
  if (status < 0) throw Error("HDF5: " + what + " failed");
}

/// Silence HDF5's own error stack printing: we throw with our own message. And keep the
/// library from closing, at exit, files whose close failed (a full disk): its exit handler
/// then crashed in H5F__close_cb. Every file is closed by its Handle, and a file whose close
/// failed is removed by its Writer; nothing is left for the exit handler to do.
struct QuietErrors {
  QuietErrors() {
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
};
const QuietErrors quiet_errors_once;

/// The name of the file holding `obj`, for messages.
std::string file_name(hid_t obj) {
  const ssize_t n = H5Fget_name(obj, nullptr, 0);
  if (n <= 0) return "<unnamed file>";
  std::string s(static_cast<std::size_t>(n) + 1, '\0');
  H5Fget_name(obj, s.data(), s.size());
  s.resize(static_cast<std::size_t>(n));
  return s;
}

/// A guard on one small read of a file's metadata (an attribute, a name, a group, the visit of
/// a file on opening it): libhdf5 trusts structures it has no checksum for, the global heap
/// collections where the variable-length strings live (any file-format version). A zeroed
/// object header there has size 0, and the collection's decoder steps by it on the spot, for
/// ever; a flipped bit in an object's size makes H5HG_read copy past the collection (SIGSEGV).
/// So, while a guard is armed: once the calling thread has spent kReadGuardCpuS of CPU time
/// in one such read, or if the library faults (SIGSEGV, SIGBUS), the process removes its locks
/// and temporaries and exits 2 with "PROGRAM: FILE: cannot be read (a damaged file: reading
/// hangs)" or "(... reading it crashed the HDF5 library)" (ws::exit_now; the read cannot be
/// abandoned: the library's state is not to be used again). A fault outside a guard keeps its
/// default action. CPU time of the thread, not wall time: a slow or busy disk, a loaded machine
/// or a stopped process is no reason to refuse a file, and such a read takes well under a
/// millisecond. Guards nest: an inner one restarts the outermost's clock (each small read has
/// the whole limit) and ends nothing.
constexpr int kReadGuardCpuS = 2;

struct GuardMessage {  // prepared before the guard is armed, written by the handlers
  char text[PATH_MAX + 128];
  std::size_t length = 0;
  void set(const std::string& file, const char* why) {
    std::string m = fmt::format("{}: {}: cannot be read (a damaged file: {})", program_invocation_short_name, file, why);
    m.resize(std::min(m.size(), sizeof text - 1));
    m += '\n';
    std::memcpy(text, m.data(), m.size());
    length = m.size();
  }
};
GuardMessage g_hangs, g_crashed;
std::atomic<bool> g_guard_armed{false};
static_assert(std::atomic<bool>::is_always_lock_free, "read by a signal handler");

void on_deadline(int sig, siginfo_t* info, void*) {
  if (info->si_code != SI_TIMER) {  // not the deadline's: SIGALRM's default action
    ::signal(sig, SIG_DFL);
    ::raise(sig);
    return;
  }
  if (g_guard_armed.load()) ws::exit_now(g_hangs.text, g_hangs.length, kExitBadInput);
}

struct sigaction g_previous_segv {}, g_previous_bus {};  // what a fault outside a guarded read gets

void on_fault(int sig, siginfo_t*, void*) {
  if (g_guard_armed.load()) ws::exit_now(g_crashed.text, g_crashed.length, kExitBadInput);
  // Not in a guarded read: the handler there was before (the default action, or a sanitizer's),
  // which gets the fault when the faulting instruction runs again.
  ::sigaction(sig, sig == SIGSEGV ? &g_previous_segv : &g_previous_bus, nullptr);
}

class ReadGuard {
 public:
  /// For a read of the file holding `obj` (named in the message).
  explicit ReadGuard(hid_t obj) { start([obj] { return file_name(obj); }); }
  explicit ReadGuard(const std::filesystem::path& file) { start([&file] { return file.string(); }); }
  ReadGuard(const ReadGuard&) = delete;
  ReadGuard& operator=(const ReadGuard&) = delete;
  ~ReadGuard() {
    if (outer_ != this) return;
    g_guard_armed.store(false);
    ::timer_delete(timer_);
    outer_ = nullptr;
  }
  /// The whole limit again, for the next small read under the outermost deadline.
  static void restart() {
    if (outer_ == nullptr) return;
    struct itimerspec limit {};
    limit.it_value.tv_sec = kReadGuardCpuS;
    ::timer_settime(outer_->timer_, 0, &limit, nullptr);
  }

 private:
  /// Nested: restart the outermost; else arm a timer for the file `name()` names.
  template <class Name>
  void start(const Name& name) {
    if (outer_ != nullptr) {
      restart();
    } else {
      arm(name());
    }
  }
  void arm(const std::string& file) {
    static const bool installed = [] {
      const auto handle = [](int sig, void (*handler)(int, siginfo_t*, void*), struct sigaction* previous) {
        struct sigaction sa {};
        sa.sa_sigaction = handler;
        sigemptyset(&sa.sa_mask);
        sa.sa_flags = SA_SIGINFO | SA_RESTART;
        return ::sigaction(sig, &sa, previous) == 0;
      };
      return handle(SIGALRM, on_deadline, nullptr) && handle(SIGSEGV, on_fault, &g_previous_segv) &&
             handle(SIGBUS, on_fault, &g_previous_bus);
    }();
    struct sigevent ev {};
    ev.sigev_notify = SIGEV_SIGNAL;
    ev.sigev_signo = SIGALRM;
    if (!installed || ::timer_create(CLOCK_THREAD_CPUTIME_ID, &ev, &timer_) != 0) return;  // then no limit
    g_hangs.set(file, "reading hangs");
    g_crashed.set(file, "reading it crashed the HDF5 library");
    g_guard_armed.store(true);
    outer_ = this;
    restart();
  }

  static thread_local ReadGuard* outer_;
  timer_t timer_{};
};
thread_local ReadGuard* ReadGuard::outer_ = nullptr;

/// A failed write of `path`: the reason (errno, and whether the disk is full) and the file.
void check_write(herr_t status, const std::string& what, const std::filesystem::path& path) {
  if (status < 0) throw Error("HDF5: " + what + ": " + write_failure(path, errno));
}

Handle string_type(std::size_t len) {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose, "H5Tcopy");
  check(H5Tset_size(t.get(), std::max<std::size_t>(len, 1)), "H5Tset_size");
  check(H5Tset_strpad(t.get(), H5T_STR_NULLTERM), "H5Tset_strpad");
  return t;
}

/// Variable-length UTF-8 string: h5py reads it as str (attrs['unit'] == 'Pa' holds).
Handle vl_string_type() {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose, "H5Tcopy");
  check(H5Tset_size(t.get(), H5T_VARIABLE), "H5Tset_size");
  check(H5Tset_cset(t.get(), H5T_CSET_UTF8), "H5Tset_cset");
  return t;
}

/// h5py's boolean: an enum {FALSE = 0, TRUE = 1} over a signed 8-bit integer.
Handle bool_type(hid_t base) {
  Handle t(H5Tenum_create(base), H5Tclose, "H5Tenum_create");
  const std::int8_t no = 0, yes = 1;
  check(H5Tenum_insert(t.get(), "FALSE", &no), "H5Tenum_insert");
  check(H5Tenum_insert(t.get(), "TRUE", &yes), "H5Tenum_insert");
  return t;
}

void write_scalar_attr(hid_t obj, const std::string& name, hid_t mem_type, hid_t file_type, const void* value) {
  if (H5Aexists(obj, name.c_str()) > 0) check(H5Adelete(obj, name.c_str()), "H5Adelete " + name);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, "H5Screate");
  Handle a(H5Acreate2(obj, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
           "H5Acreate " + name);
  check(H5Awrite(a.get(), mem_type, value), "H5Awrite " + name);
}

}  // namespace

Handle::Handle(hid_t id, Closer closer, const std::string& what) : id_(id), closer_(closer) {
  if (id < 0) throw Error("HDF5: " + what + " failed");
}

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    reset();
    id_ = o.id_;
    closer_ = o.closer_;
    o.id_ = H5I_INVALID_HID;
  }
  return *this;
}

void Handle::reset() { (void)close(); }

herr_t Handle::close() {
  herr_t status = 0;
  if (id_ >= 0 && closer_) status = closer_(id_);
  id_ = H5I_INVALID_HID;
  return status;
}

Group Group::create_group(const std::string& name) {
  return Group(Handle(H5Gcreate2(id(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                      "create group " + name));
}

Group Group::open_group(const std::string& name) const {
  const ReadGuard limit(id());
  if (!has(name))
    throw CorruptFile(fmt::format("{}: no group '{}' (not the kind of file expected here, or damaged)",
                                  file_name(id()), name));
  const hid_t g = H5Gopen2(id(), name.c_str(), H5P_DEFAULT);
  if (g < 0) throw CorruptFile(fmt::format("{}: group '{}' cannot be opened (a damaged file)", file_name(id()), name));
  return Group(Handle(g, H5Gclose, "open group " + name));
}

bool Group::has(const std::string& name) const {
  const ReadGuard limit(id());
  return H5Lexists(id(), name.c_str(), H5P_DEFAULT) > 0;
}
bool Group::has_attr(const std::string& name) const {
  const ReadGuard limit(id());
  return H5Aexists(id(), name.c_str()) > 0;
}

void Group::attr(const std::string& name, double value, const std::string& unit) {
  write_scalar_attr(id(), name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, &value);
  if (!unit.empty()) attr(name + "_unit", unit);
}

void Group::attr(const std::string& name, long long value, const std::string& unit) {
  const std::int64_t v = value;
  write_scalar_attr(id(), name, H5T_NATIVE_INT64, H5T_STD_I64LE, &v);
  if (!unit.empty()) attr(name + "_unit", unit);
}

void Group::attr(const std::string& name, const std::string& value) {
  Handle t = vl_string_type();
  const char* p = value.c_str();
  write_scalar_attr(id(), name, t.get(), t.get(), &p);
}

void Group::attr(const std::string& name, bool value) {
  Handle mem = bool_type(H5T_NATIVE_INT8), file = bool_type(H5T_STD_I8LE);
  const std::int8_t v = value ? 1 : 0;
  write_scalar_attr(id(), name, mem.get(), file.get(), &v);
}

double Group::attr_real(const std::string& name) const {
  const ReadGuard limit(id());
  if (!has_attr(name)) throw Error("HDF5: no attribute '" + name + "'");
  Handle a(H5Aopen(id(), name.c_str(), H5P_DEFAULT), H5Aclose, "open attribute " + name);
  double v = 0;
  check(H5Aread(a.get(), H5T_NATIVE_DOUBLE, &v), "read attribute " + name);
  return v;
}

long long Group::attr_int(const std::string& name) const {
  const ReadGuard limit(id());
  if (!has_attr(name)) throw Error("HDF5: no attribute '" + name + "'");
  Handle a(H5Aopen(id(), name.c_str(), H5P_DEFAULT), H5Aclose, "open attribute " + name);
  Handle ft(H5Aget_type(a.get()), H5Tclose, "attribute type " + name);
  if (H5Tget_class(ft.get()) == H5T_ENUM) {  // a boolean
    Handle mem = bool_type(H5T_NATIVE_INT8);
    std::int8_t b = 0;
    check(H5Aread(a.get(), mem.get(), &b), "read attribute " + name);
    return b;
  }
  std::int64_t v = 0;
  check(H5Aread(a.get(), H5T_NATIVE_INT64, &v), "read attribute " + name);
  return v;
}

bool Group::attr_bool(const std::string& name) const { return attr_int(name) != 0; }

std::string Group::attr_string(const std::string& name) const {
  const ReadGuard limit(id());
  if (!has_attr(name)) throw Error("HDF5: no attribute '" + name + "'");
  Handle a(H5Aopen(id(), name.c_str(), H5P_DEFAULT), H5Aclose, "open attribute " + name);
  Handle ft(H5Aget_type(a.get()), H5Tclose, "attribute type " + name);
  if (H5Tget_class(ft.get()) != H5T_STRING) throw Error("HDF5: attribute '" + name + "' is not a string");
  if (H5Tis_variable_str(ft.get()) > 0) {
    Handle mt = vl_string_type();
    char* p = nullptr;
    check(H5Aread(a.get(), mt.get(), &p), "read attribute " + name);
    std::string v = p ? p : "";
    H5free_memory(p);
    return v;
  }
  const std::size_t n = H5Tget_size(ft.get());  // fixed length (files of earlier versions)
  std::string buf(n, '\0');
  Handle mt = string_type(n);
  check(H5Aread(a.get(), mt.get(), buf.data()), "read attribute " + name);
  buf.resize(std::strlen(buf.c_str()));
  return buf;
}

std::vector<std::string> Group::attr_names() const {
  const ReadGuard limit(id());
  std::vector<std::string> names;
  H5O_info_t info;
  check(H5Oget_info2(id(), &info, H5O_INFO_NUM_ATTRS), "H5Oget_info");
  for (hsize_t i = 0; i < info.num_attrs; ++i) {
    const ssize_t n = H5Aget_name_by_idx(id(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (n < 0) throw CorruptFile(fmt::format("{}: attribute {} cannot be read (a damaged file)", file_name(id()), i));
    std::string s(static_cast<std::size_t>(n) + 1, '\0');
    H5Aget_name_by_idx(id(), ".", H5_INDEX_NAME, H5_ITER_INC, i, s.data(), s.size(), H5P_DEFAULT);
    s.resize(static_cast<std::size_t>(n));
    names.push_back(s);
  }
  return names;
}

namespace {
template <class T>
void write_array(hid_t group, const std::string& name, const T* data, std::size_t count,
                 const std::vector<std::size_t>& dims, hid_t mem_type, hid_t file_type) {
  std::size_t n = 1;
  std::vector<hsize_t> hd;
  for (auto d : dims) {
    n *= d;
    hd.push_back(d);
  }
  if (n != count) throw Error(fmt::format("HDF5: dataset '{}' has {} values but dims give {}", name, count, n));
  if (H5Lexists(group, name.c_str(), H5P_DEFAULT) > 0) check(H5Ldelete(group, name.c_str(), H5P_DEFAULT), "delete " + name);
  Handle space(H5Screate_simple(static_cast<int>(hd.size()), hd.data(), nullptr), H5Sclose, "dataspace " + name);
  // Every non-empty dataset carries a Fletcher32 checksum per chunk, verified by H5Dread:
  // a flipped bit in the raw data makes the read fail instead of changing a result.
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "dataset properties " + name);
  if (n > 0) {
    std::vector<hsize_t> chunk = hd;  // rows of at most ~1 MiB per chunk
    std::size_t row = 1;
    for (std::size_t i = 1; i < chunk.size(); ++i) row *= chunk[i];
    chunk[0] = std::clamp<hsize_t>((std::size_t{1} << 17) / std::max<std::size_t>(row, 1), 1, hd[0]);
    check(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()), "chunk " + name);
    check(H5Pset_fletcher32(dcpl.get()), "checksum filter " + name);
  }
  Handle ds(H5Dcreate2(group, name.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), H5Dclose,
            "create dataset " + name);
  if (n > 0)
    check_write(H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write dataset " + name,
                file_name(group));
  check_write(ds.close(), "close dataset " + name, file_name(group));
}


template <class T>
std::vector<T> read_array(hid_t group, const std::string& name, std::vector<std::size_t>* dims, hid_t mem_type) {
  // An input without the dataset, or whose dataset cannot be opened, is the wrong or a damaged file (exit 2).
  if (H5Lexists(group, name.c_str(), H5P_DEFAULT) <= 0)
    throw CorruptFile(fmt::format("{}: no dataset '{}' (not the kind of file expected here, or damaged)",
                                  file_name(group), name));
  const hid_t d = H5Dopen2(group, name.c_str(), H5P_DEFAULT);
  if (d < 0) throw CorruptFile(fmt::format("{}: dataset '{}' cannot be opened (a damaged file)", file_name(group), name));
  Handle ds(d, H5Dclose, "open dataset " + name);
  Handle space(H5Dget_space(ds.get()), H5Sclose, "dataspace " + name);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> hd(static_cast<std::size_t>(std::max(rank, 0)));
  H5Sget_simple_extent_dims(space.get(), hd.data(), nullptr);
  std::size_t n = 1;
  if (dims) dims->clear();
  for (auto d : hd) {
    n *= d;
    if (dims) dims->push_back(d);
  }
  std::vector<T> out(n);
  if (n > 0 && H5Dread(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    throw CorruptFile(fmt::format("{}: dataset '{}' cannot be read: its checksum does not match or its data are "
                                  "damaged (a corrupt or truncated file)", file_name(group), name));
  return out;
}
}  // namespace

void Group::write_nd(const std::string& name, std::span<const double> data, const std::vector<std::size_t>& dims,
                     const std::string& unit, const std::string& description) {
  write_array(id(), name, data.data(), data.size(), dims, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE);
  Group ds(Handle(H5Oopen(id(), name.c_str(), H5P_DEFAULT), H5Oclose, "open " + name));
  ds.attr("unit", unit.empty() ? std::string("1") : unit);
  if (!description.empty()) ds.attr("description", description);
}

void Group::write_int(const std::string& name, std::span<const std::int64_t> data, const std::vector<std::size_t>& dims,
                      const std::string& description) {
  write_array(id(), name, data.data(), data.size(), dims, H5T_NATIVE_INT64, H5T_STD_I64LE);
  Group ds(Handle(H5Oopen(id(), name.c_str(), H5P_DEFAULT), H5Oclose, "open " + name));
  ds.attr("unit", "1");
  if (!description.empty()) ds.attr("description", description);
}

std::vector<double> Group::read(const std::string& name, std::vector<std::size_t>* dims) const {
  return read_array<double>(id(), name, dims, H5T_NATIVE_DOUBLE);
}

std::vector<std::int64_t> Group::read_int(const std::string& name, std::vector<std::size_t>* dims) const {
  return read_array<std::int64_t>(id(), name, dims, H5T_NATIVE_INT64);
}

std::string Group::dataset_unit(const std::string& name) const {
  Group ds(Handle(H5Oopen(id(), name.c_str(), H5P_DEFAULT), H5Oclose, "open " + name));
  return ds.attr_string("unit");
}

std::vector<std::string> Group::dataset_names() const {
  const ReadGuard limit(id());
  std::vector<std::string> names;
  H5G_info_t info;
  check(H5Gget_info(id(), &info), "H5Gget_info");
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t n = H5Lget_name_by_idx(id(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    std::string s(static_cast<std::size_t>(n) + 1, '\0');
    H5Lget_name_by_idx(id(), ".", H5_INDEX_NAME, H5_ITER_INC, i, s.data(), s.size(), H5P_DEFAULT);
    s.resize(static_cast<std::size_t>(n));
    H5O_info_t oi;
    if (H5Oget_info_by_name2(id(), s.c_str(), &oi, H5O_INFO_BASIC, H5P_DEFAULT) >= 0 && oi.type == H5O_TYPE_DATASET)
      names.push_back(s);
  }
  return names;
}

namespace {
std::vector<hsize_t> dataset_extent(hid_t ds, const std::string& name) {
  Handle space(H5Dget_space(ds), H5Sclose, "dataspace " + name);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> d(static_cast<std::size_t>(std::max(rank, 0)));
  H5Sget_simple_extent_dims(space.get(), d.data(), nullptr);
  return d;
}
}  // namespace

void Group::attach_scales(const std::vector<std::string>& axes) {
  // Start from no attachments: a group copied from another file (H5Ocopy) carries
  // references into that file, which H5DS cannot follow.
  for (const std::string& name : dataset_names())
    for (const char* list : {"DIMENSION_LIST", "REFERENCE_LIST"})
      if (H5Aexists_by_name(id(), name.c_str(), list, H5P_DEFAULT) > 0)
        check(H5Adelete_by_name(id(), name.c_str(), list, H5P_DEFAULT), std::string("delete ") + list + " of " + name);
  std::vector<Handle> scale;
  std::vector<hsize_t> length;
  for (const std::string& a : axes) {
    scale.emplace_back(H5Dopen2(id(), a.c_str(), H5P_DEFAULT), H5Dclose, "open dataset " + a);
    const auto d = dataset_extent(scale.back().get(), a);
    if (d.size() != 1) throw Error("HDF5: dimension scale '" + a + "' is not 1-D");
    length.push_back(d[0]);
    if (H5DSis_scale(scale.back().get()) <= 0) check(H5DSset_scale(scale.back().get(), a.c_str()), "H5DSset_scale " + a);
  }
  for (const std::string& name : dataset_names()) {
    if (std::find(axes.begin(), axes.end(), name) != axes.end()) continue;
    Handle ds(H5Dopen2(id(), name.c_str(), H5P_DEFAULT), H5Dclose, "open dataset " + name);
    const auto d = dataset_extent(ds.get(), name);
    if (d != length) continue;
    for (unsigned k = 0; k < axes.size(); ++k)
      check(H5DSattach_scale(ds.get(), scale[k].get(), k), "H5DSattach_scale " + axes[k] + " to " + name);
  }
}

std::vector<std::string> Group::attached_scales(const std::string& name, unsigned dim) const {
  const ReadGuard limit(id());  // DIMENSION_LIST is variable-length: in the global heap
  Handle ds(H5Dopen2(id(), name.c_str(), H5P_DEFAULT), H5Dclose, "open dataset " + name);
  std::vector<std::string> out;
  const auto visit = [](hid_t, unsigned, hid_t scale, void* data) -> herr_t {
    const ssize_t n = H5DSget_scale_name(scale, nullptr, 0);
    std::string s(static_cast<std::size_t>(std::max<ssize_t>(n, 0)) + 1, '\0');
    if (n > 0) H5DSget_scale_name(scale, s.data(), s.size());
    s.resize(static_cast<std::size_t>(std::max<ssize_t>(n, 0)));
    static_cast<std::vector<std::string>*>(data)->push_back(s);
    return 0;
  };
  if (H5DSget_num_scales(ds.get(), dim) > 0) check(H5DSiterate_scales(ds.get(), dim, nullptr, visit, &out), "H5DSiterate_scales");
  return out;
}

Writer::Writer(std::filesystem::path final_path) : final_(std::move(final_path)) {
  tmp_ = final_;
  tmp_ += fmt::format(".partial-{}", static_cast<long>(::getpid()));
  if (final_.has_parent_path()) std::filesystem::create_directories(final_.parent_path());
  scratch_ = ScratchPath(tmp_);
  // File format 1.10 or later: object headers (attributes included) and the chunk indexes
  // carry checksums too (with 1.8's B-tree index a damaged entry read as zeros, silently).
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "file access properties");
  check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V110, H5F_LIBVER_LATEST), "file format version");
  // H5Fclose in stage() closes the file for real even while the caller still holds groups of
  // it (they are closed with it): the file must be closed, its superblock's "open for
  // writing" mark cleared, before it is renamed into place. Otherwise a process killed
  // between the rename and the last group's close left an unreadable file.
  check(H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG), "file close degree");
  const hid_t f = H5Fcreate(tmp_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get());
  if (f < 0) {
    const int err = errno;
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
    throw Error("HDF5: cannot create " + tmp_.string() + ": " + write_failure(tmp_, err));
  }
  file_ = Handle(f, H5Fclose, "create file " + tmp_.string());
  root_ = std::make_unique<Group>(Handle(H5Gopen2(file_.get(), "/", H5P_DEFAULT), H5Gclose, "open root"));
}

Writer::~Writer() {
  if (committed_) return;
  root_.reset();
  file_.reset();
  std::error_code ec;
  std::filesystem::remove(tmp_, ec);
}

void Writer::commit() {
  if (committed_) throw Error("HDF5: file committed twice: " + final_.string());
  stage();
  std::error_code ec;
  std::filesystem::rename(tmp_, final_, ec);
  if (ec) throw Error(fmt::format("cannot rename {} to {}: {}", tmp_.string(), final_.string(), ec.message()));
  committed_ = true;
  scratch_.release();
}

void Writer::stage() {
  if (staged_) return;
  root_->attr(kCompleteAttr, 1LL);
  root_.reset();
  check_write(H5Fflush(file_.get(), H5F_SCOPE_GLOBAL), "flush", tmp_);
  check_write(file_.close(), "close", tmp_);
  staged_ = true;
}



Reader::Reader(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw Error("no such file: " + path.string());
  const ReadGuard limit(path);  // restarted for each object visited
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) throw IncompleteFile(path.string() + ": not a readable HDF5 file (incomplete or corrupt)");
  file_ = Handle(f, H5Fclose, "open file");
  // Visit every object once: each object header (attributes included) is read, which checks
  // its checksum, so a damaged file is refused here (exit 2) rather than failing somewhere
  // in its reader with HDF5's own text. Raw data are checked by H5Dread (Fletcher32).
  // The attributes too: many are stored apart from the header (dense storage, own checksums).
  const auto visit = [](hid_t file, const char* name, const H5O_info_t*, void*) -> herr_t {
    ReadGuard::restart();
    const auto each = [](hid_t, const char*, const H5A_info_t*, void*) -> herr_t { return 0; };
    return H5Aiterate_by_name(file, name, H5_INDEX_NAME, H5_ITER_NATIVE, nullptr, each, nullptr, H5P_DEFAULT) < 0 ? -1
                                                                                                                   : 0;
  };
  if (H5Ovisit2(file_.get(), H5_INDEX_NAME, H5_ITER_NATIVE, visit, nullptr, H5O_INFO_ALL) < 0)
    throw CorruptFile(path.string() + ": damaged HDF5 file (an object fails its checksum or cannot be read); refusing "
                                      "to read it");
  const hid_t root = H5Gopen2(file_.get(), "/", H5P_DEFAULT);
  if (root < 0) throw CorruptFile(path.string() + ": damaged HDF5 file (its root group cannot be opened)");
  root_ = std::make_unique<Group>(Handle(root, H5Gclose, "open root"));
  if (!root_->has_attr(kCompleteAttr) || root_->attr_int(kCompleteAttr) != 1)
    throw IncompleteFile(path.string() + ": the writer did not finish this file (no completion mark); refusing to read it");
}

}  // namespace ws::h5
