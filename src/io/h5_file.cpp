#include "segdem/io/h5_file.hpp"

#include "segdem/parallel/comm.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <type_traits>

namespace segdem::h5 {

namespace {

// " (on rank 1)", " (on rank 0 and 2 other ranks)"; nothing when every rank failed (a property
// of the file, not of a rank).
std::string on_ranks(const Comm::Failure& f, int size) {
  if (f.ranks_failed >= size) return "";
  std::string s = " (on rank " + std::to_string(f.rank);
  if (f.ranks_failed > 1)
    s += " and " + std::to_string(f.ranks_failed - 1) + " other rank" +
         (f.ranks_failed > 2 ? "s" : "");
  return s + ")";
}

// Runs f; on a collectively opened file (comm != MPI_COMM_NULL) every rank then learns whether f
// failed on any rank, and all of them throw the lowest failing rank's error. An error that is
// already collective (a nested call agreed on it) passes through without another exchange: every
// rank has it.
template <class F>
auto agreed(MPI_Comm comm, F&& f) -> std::invoke_result_t<F&> {
  using R = std::invoke_result_t<F&>;
  if (comm == MPI_COMM_NULL) return f();
  std::string error;
  std::optional<std::conditional_t<std::is_void_v<R>, int, R>> result;
  try {
    if constexpr (std::is_void_v<R>) {
      f();
      result.emplace(0);
    } else {
      result.emplace(f());
    }
  } catch (const H5Error& e) {
    if (e.collective()) throw;
    error = e.what();
  } catch (const std::exception& e) {
    error = e.what();
  }
  if (!result && error.empty()) error = "unknown error";
  const Comm c(comm);
  const Comm::Failure failure = c.first_failure(result ? 0 : 1, error);
  if (failure.code != 0) throw H5Error(failure.message + on_ranks(failure, c.size()), true);
  if constexpr (!std::is_void_v<R>) return std::move(*result);
}

// SEGDEM_TEST_FAIL_WRITE=RANK:NAME[:NTH] (test only, see the header).
struct Injection {
  int rank = -1;
  std::string name;
  long nth = 1;
  long seen = 0;
  std::string text;
};

Injection& injection() {
  static Injection inj = [] {
    Injection i;
    const char* env = std::getenv("SEGDEM_TEST_FAIL_WRITE");
    if (!env || !*env) return i;
    i.text = env;
    const std::string v = env;
    const std::size_t a = v.find(':');
    if (a == std::string::npos) return i;
    const std::size_t b = v.find(':', a + 1);
    i.name = v.substr(a + 1, b == std::string::npos ? std::string::npos : b - a - 1);
    try {
      i.rank = std::stoi(v.substr(0, a));
      if (b != std::string::npos) i.nth = std::stol(v.substr(b + 1));
    } catch (const std::exception&) {
      i.rank = -1;
    }
    return i;
  }();
  return inj;
}

// True when this call (a write of dataset `path`, or "@close") is the one to fail.
bool inject_failure(const std::string& path) {
  Injection& inj = injection();
  if (inj.rank < 0 || inj.name.empty()) return false;
  const bool match =
      inj.name == "@close"
          ? path == "@close"
          : path.size() >= inj.name.size() &&
                path.compare(path.size() - inj.name.size(), inj.name.size(), inj.name) == 0 &&
                (path.size() == inj.name.size() || path[path.size() - inj.name.size() - 1] == '/');
  if (!match) return false;
  int initialized = 0, rank = 0;
  MPI_Initialized(&initialized);
  if (initialized) MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  return rank == inj.rank && ++inj.seen == inj.nth;
}

std::string injected_note() {
  return " (test failure injected by SEGDEM_TEST_FAIL_WRITE=" + injection().text + ")";
}

} // namespace

void silence_errors() {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

std::string last_error() {
  // Walking upward starts at the innermost call, which carries the specific reason
  // ("truncated file: eof = ...", "file signature not found").
  std::string msg;
  auto visit = [](unsigned n, const H5E_error2_t* e, void* out) -> herr_t {
    auto* s = static_cast<std::string*>(out);
    if (s->empty() && e->desc && *e->desc) *s = e->desc;
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, visit, &msg);
  H5Eclear2(H5E_DEFAULT);
  return msg;
}

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    reset();
    id_ = std::exchange(o.id_, H5I_INVALID_HID);
    close_ = o.close_;
  }
  return *this;
}

void Handle::reset() {
  if (id_ >= 0 && close_) close_(id_);
  id_ = H5I_INVALID_HID;
}

herr_t Handle::close() {
  herr_t status = 0;
  if (id_ >= 0 && close_) status = close_(id_);
  id_ = H5I_INVALID_HID;
  return status;
}

namespace {
[[noreturn]] void fail(const std::string& where, const std::string& what) {
  const std::string detail = last_error();
  throw H5Error(where + ": " + what + (detail.empty() ? "" : " (HDF5: " + detail + ")"));
}
} // namespace

Handle checked(hid_t id, Handle::Closer close, const std::string& where, const std::string& what) {
  if (id < 0) fail(where, what);
  return Handle(id, close);
}

void check(herr_t status, const std::string& where, const std::string& what) {
  if (status < 0) fail(where, what);
}

std::string Object::where() const {
  return path_ == "/" ? "'" + file_ + "'" : "'" + file_ + "':" + path_;
}

std::string Object::child_path(const std::string& name) const {
  if (!name.empty() && name.front() == '/') return name;
  return path_ == "/" ? "/" + name : path_ + "/" + name;
}

namespace {
Handle parallel_fapl(const std::string& where, MPI_Comm comm) {
  Handle fapl = checked(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, where, "cannot create fapl");
  check(H5Pset_fapl_mpio(fapl.get(), comm, MPI_INFO_NULL), where, "cannot select MPI-IO");
  check(H5Pset_all_coll_metadata_ops(fapl.get(), true), where, "cannot set collective reads");
  check(H5Pset_coll_metadata_write(fapl.get(), true), where, "cannot set collective writes");
  return fapl;
}

// The checks before an open, with their messages.
void check_readable(const std::string& path) {
  const std::string where = "'" + path + "'";
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw H5Error(where + ": no such file");
  if (!std::filesystem::is_regular_file(path, ec)) throw H5Error(where + ": not a regular file");
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw H5Error(where + " is not an HDF5 file (no HDF5 signature)");
  }
}

constexpr const char* kCannotOpen =
    "cannot open: the file is truncated, damaged or still being written";
} // namespace

Object create_parallel(const std::string& path, MPI_Comm comm) {
  silence_errors();
  return agreed(comm, [&] {
    const std::string where = "'" + path + "'";
    Handle fapl = parallel_fapl(where, comm);
    Handle f = checked(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose,
                       where, "cannot create file");
    return Object(std::move(f), path, "/", comm);
  });
}

Object open_parallel_read(const std::string& path, MPI_Comm comm) {
  silence_errors();
  agreed(comm, [&] { check_readable(path); }); // every rank passes, before the collective open
  return agreed(comm, [&] {
    const std::string where = "'" + path + "'";
    Handle fapl = parallel_fapl(where, comm);
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get());
    if (f < 0) fail(where, kCannotOpen);
    return Object(Handle(f, H5Fclose), path, "/", comm);
  });
}

Object create_serial(const std::string& path) {
  silence_errors();
  Handle f = checked(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose,
                     "'" + path + "'", "cannot create file");
  return Object(std::move(f), path, "/");
}

Object open_read(const std::string& path) {
  silence_errors();
  check_readable(path);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) fail("'" + path + "'", kCannotOpen);
  return Object(Handle(f, H5Fclose), path, "/");
}

void close_file(Object& file) {
  const MPI_Comm comm = file.comm();
  agreed(comm, [&] {
    unsigned intent = 0; // the injected close failure is for files being written
    const bool writing = H5Fget_intent(file.id(), &intent) >= 0 && (intent & H5F_ACC_RDWR) != 0;
    check(file.handle().close(), file.where(), "cannot close file (data may not be on disk)");
    if (comm != MPI_COMM_NULL && writing && inject_failure("@close"))
      throw H5Error(file.where() + ": cannot close file (data may not be on disk)" +
                    injected_note());
  });
}

Object create_group(const Object& parent, const std::string& name) {
  return agreed(parent.comm(), [&] {
    const std::string path = parent.child_path(name);
    const std::string where = "'" + parent.file() + "':" + path;
    Handle lcpl = checked(H5Pcreate(H5P_LINK_CREATE), H5Pclose, where, "cannot create lcpl");
    check(H5Pset_create_intermediate_group(lcpl.get(), 1), where, "cannot set lcpl");
    Handle g = checked(H5Gcreate2(parent.id(), name.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT),
                       H5Gclose, where, "cannot create group");
    return Object(std::move(g), parent.file(), path, parent.comm());
  });
}

Object open_group(const Object& parent, const std::string& name) {
  return agreed(parent.comm(), [&] {
    const std::string path = parent.child_path(name);
    if (!exists(parent, name)) throw H5Error("'" + parent.file() + "': missing group " + path);
    Handle g = checked(H5Gopen2(parent.id(), name.c_str(), H5P_DEFAULT), H5Gclose,
                       "'" + parent.file() + "':" + path, "cannot open group");
    return Object(std::move(g), parent.file(), path, parent.comm());
  });
}

bool exists(const Object& parent, const std::string& name) {
  std::string prefix;
  std::size_t start = 0;
  while (start <= name.size()) {
    const std::size_t slash = std::min(name.find('/', start), name.size());
    const std::string part = name.substr(start, slash - start);
    if (!part.empty()) {
      prefix += (prefix.empty() ? "" : "/") + part;
      const htri_t e = H5Lexists(parent.id(), prefix.c_str(), H5P_DEFAULT);
      if (e <= 0) {
        H5Eclear2(H5E_DEFAULT);
        return false;
      }
    }
    start = slash + 1;
  }
  return true;
}

void hard_link(const Object& target, const Object& parent, const std::string& name) {
  agreed(parent.comm(), [&] {
    check(H5Lcreate_hard(target.id(), ".", parent.id(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
          "'" + parent.file() + "':" + parent.child_path(name), "cannot create link");
  });
}

std::vector<std::string> children(const Object& group) {
  return agreed(group.comm(), [&] {
    std::vector<std::string> names;
    auto visit = [](hid_t, const char* name, const H5L_info_t*, void* out) -> herr_t {
      static_cast<std::vector<std::string>*>(out)->emplace_back(name);
      return 0;
    };
    check(H5Literate(group.id(), H5_INDEX_NAME, H5_ITER_INC, nullptr, visit, &names), group.where(),
          "cannot list the group");
    return names;
  });
}

hid_t file_type(ElementType t) {
  switch (t) {
  case ElementType::Int32:
    return H5T_STD_I32LE;
  case ElementType::Int64:
    return H5T_STD_I64LE;
  case ElementType::Float64:
    break;
  }
  return H5T_IEEE_F64LE;
}

hid_t native_type(ElementType t) {
  switch (t) {
  case ElementType::Int32:
    return H5T_NATIVE_INT32;
  case ElementType::Int64:
    return H5T_NATIVE_INT64;
  case ElementType::Float64:
    break;
  }
  return H5T_NATIVE_DOUBLE;
}

Object create_dataset(const Object& parent, const std::string& name, hid_t type,
                      const std::vector<hsize_t>& d, hid_t dcpl) {
  return agreed(parent.comm(), [&] {
    const std::string path = parent.child_path(name);
    const std::string where = "'" + parent.file() + "':" + path;
    Handle space = d.empty()
                       ? scalar_space()
                       : checked(H5Screate_simple(static_cast<int>(d.size()), d.data(), nullptr),
                                 H5Sclose, where, "cannot create dataspace");
    Handle own;
    if (dcpl == H5P_DEFAULT) { // contiguous; every element is written, so never write fill values
      own = checked(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, where, "cannot create dcpl");
      check(H5Pset_fill_time(own.get(), H5D_FILL_TIME_NEVER), where, "cannot set fill time");
      dcpl = own.get();
    }
    Handle lcpl = checked(H5Pcreate(H5P_LINK_CREATE), H5Pclose, where, "cannot create lcpl");
    check(H5Pset_create_intermediate_group(lcpl.get(), 1), where, "cannot set lcpl");
    Handle ds = checked(
        H5Dcreate2(parent.id(), name.c_str(), type, space.get(), lcpl.get(), dcpl, H5P_DEFAULT),
        H5Dclose, where, "cannot create dataset");
    return Object(std::move(ds), parent.file(), path, parent.comm());
  });
}

Object open_dataset(const Object& parent, const std::string& name) {
  return agreed(parent.comm(), [&] {
    const std::string path = parent.child_path(name);
    if (!exists(parent, name)) throw H5Error("'" + parent.file() + "': missing dataset " + path);
    Handle ds = checked(H5Dopen2(parent.id(), name.c_str(), H5P_DEFAULT), H5Dclose,
                        "'" + parent.file() + "':" + path, "cannot open dataset");
    return Object(std::move(ds), parent.file(), path, parent.comm());
  });
}

std::vector<hsize_t> dims(const Object& dataset) {
  Handle space = checked(H5Dget_space(dataset.id()), H5Sclose, dataset.where(), "no dataspace");
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) fail(dataset.where(), "cannot read the dataspace rank");
  std::vector<hsize_t> d(static_cast<std::size_t>(rank));
  if (rank > 0 && H5Sget_simple_extent_dims(space.get(), d.data(), nullptr) < 0)
    fail(dataset.where(), "cannot read the dataspace dimensions");
  return d;
}

std::string dims_string(const std::vector<hsize_t>& d) {
  std::string s = "[";
  for (std::size_t k = 0; k < d.size(); ++k) {
    if (k) s += ',';
    s += std::to_string(d[k]);
  }
  return s + "]";
}

std::pair<H5T_class_t, std::size_t> type_info(const Object& dataset) {
  Handle t = checked(H5Dget_type(dataset.id()), H5Tclose, dataset.where(), "no datatype");
  return {H5Tget_class(t.get()), H5Tget_size(t.get())};
}

namespace {
// File and memory spaces selecting rows [offset, offset + count) (nothing when count == 0).
std::pair<Handle, Handle> row_spaces(const Object& ds, hsize_t offset, hsize_t count) {
  const std::vector<hsize_t> d = dims(ds);
  Handle fs = checked(H5Dget_space(ds.id()), H5Sclose, ds.where(), "no dataspace");
  if (d.empty()) { // scalar dataset: one element or none
    Handle ms = scalar_space();
    if (count == 0) {
      check(H5Sselect_none(fs.get()), ds.where(), "cannot select none");
      check(H5Sselect_none(ms.get()), ds.where(), "cannot select none");
    }
    return {std::move(fs), std::move(ms)};
  }
  if (offset + count > d[0])
    throw H5Error(ds.where() + ": rows [" + std::to_string(offset) + ", " +
                  std::to_string(offset + count) + ") outside shape " + dims_string(d));
  std::vector<hsize_t> start(d.size(), 0), cnt = d;
  start[0] = offset;
  cnt[0] = count;
  Handle ms = checked(H5Screate_simple(static_cast<int>(cnt.size()), cnt.data(), nullptr), H5Sclose,
                      ds.where(), "cannot create memory space");
  if (count == 0) {
    check(H5Sselect_none(fs.get()), ds.where(), "cannot select none");
    check(H5Sselect_none(ms.get()), ds.where(), "cannot select none");
  } else {
    check(H5Sselect_hyperslab(fs.get(), H5S_SELECT_SET, start.data(), nullptr, cnt.data(), nullptr),
          ds.where(), "cannot select rows");
  }
  return {std::move(fs), std::move(ms)};
}

bool is_empty(const Object& ds) {
  const std::vector<hsize_t> d = dims(ds);
  return !d.empty() && d[0] == 0;
}
} // namespace

void write_rows(const Object& ds, hid_t mem_type, hsize_t offset, hsize_t count, const void* data,
                hid_t dxpl) {
  agreed(ds.comm(), [&] {
    // A dataset with no rows has no storage to write to; every rank sees the same shape, so all
    // of them skip the (collective) call together.
    if (is_empty(ds) && count == 0) return;
    auto [fs, ms] = row_spaces(ds, offset, count);
    static const double dummy = 0; // HDF5 wants a buffer even for an empty selection
    check(H5Dwrite(ds.id(), mem_type, ms.get(), fs.get(), dxpl, data ? data : &dummy), ds.where(),
          "cannot write dataset");
    if (ds.comm() != MPI_COMM_NULL && inject_failure(ds.path()))
      throw H5Error(ds.where() + ": cannot write dataset" + injected_note());
  });
}

void read_rows(const Object& ds, hid_t mem_type, hsize_t offset, hsize_t count, void* data,
               hid_t dxpl) {
  agreed(ds.comm(), [&] {
    if (is_empty(ds) && count == 0) return;
    auto [fs, ms] = row_spaces(ds, offset, count);
    double dummy = 0;
    check(H5Dread(ds.id(), mem_type, ms.get(), fs.get(), dxpl, data ? data : &dummy), ds.where(),
          "cannot read dataset (the file may be truncated or damaged)");
  });
}

template <class T>
std::vector<T> read_all(const Object& ds, const std::vector<hsize_t>& expected) {
  return agreed(ds.comm(), [&] {
    const std::vector<hsize_t> d = dims(ds);
    if (!expected.empty() && d != expected)
      throw H5Error(ds.where() + ": shape " + dims_string(d) + ", expected " +
                    dims_string(expected));
    hsize_t n = 1;
    for (hsize_t x : d) n *= x;
    std::vector<T> out(static_cast<std::size_t>(n));
    if (n > 0)
      check(H5Dread(ds.id(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()),
            ds.where(), "cannot read dataset (the file may be truncated or damaged)");
    return out;
  });
}
template std::vector<double> read_all<double>(const Object&, const std::vector<hsize_t>&);
template std::vector<std::int64_t> read_all<std::int64_t>(const Object&,
                                                          const std::vector<hsize_t>&);
template std::vector<std::int32_t> read_all<std::int32_t>(const Object&,
                                                          const std::vector<hsize_t>&);

Handle collective_transfer(bool collective) {
  Handle dxpl = checked(H5Pcreate(H5P_DATASET_XFER), H5Pclose, "HDF5", "cannot create dxpl");
  check(H5Pset_dxpl_mpio(dxpl.get(), collective ? H5FD_MPIO_COLLECTIVE : H5FD_MPIO_INDEPENDENT),
        "HDF5", "cannot set the MPI-IO transfer mode");
  return dxpl;
}

Handle string_type(std::size_t length) {
  Handle t = checked(H5Tcopy(H5T_C_S1), H5Tclose, "HDF5", "cannot copy the string type");
  check(H5Tset_size(t.get(), length + 1), "HDF5", "cannot size the string type");
  check(H5Tset_strpad(t.get(), H5T_STR_NULLTERM), "HDF5", "cannot set string padding");
  check(H5Tset_cset(t.get(), H5T_CSET_UTF8), "HDF5", "cannot set the character set");
  return t;
}

Handle scalar_space() {
  return checked(H5Screate(H5S_SCALAR), H5Sclose, "HDF5", "cannot create a scalar dataspace");
}

std::string read_string_dataset(const Object& ds) {
  return agreed(ds.comm(), [&] {
    Handle t = checked(H5Dget_type(ds.id()), H5Tclose, ds.where(), "no datatype");
    if (H5Tget_class(t.get()) != H5T_STRING || H5Tis_variable_str(t.get()) > 0)
      throw H5Error(ds.where() + ": expected a fixed-length string dataset");
    if (!dims(ds).empty()) throw H5Error(ds.where() + ": expected a scalar string dataset");
    std::vector<char> buf(H5Tget_size(t.get()) + 1, '\0');
    check(H5Dread(ds.id(), t.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), ds.where(),
          "cannot read string dataset");
    return std::string(buf.data());
  });
}

// ---- attributes ----------------------------------------------------------------------------

namespace {
std::string attr_where(const Object& obj, const std::string& name) {
  return obj.where() + " attribute '" + name + "'";
}

void write_attr_raw(const Object& obj, const std::string& name, hid_t type, hid_t space,
                    const void* data) {
  agreed(obj.comm(), [&] {
    const std::string where = attr_where(obj, name);
    if (H5Aexists(obj.id(), name.c_str()) > 0)
      check(H5Adelete(obj.id(), name.c_str()), where, "cannot replace attribute");
    Handle a = checked(H5Acreate2(obj.id(), name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT),
                       H5Aclose, where, "cannot create attribute");
    check(H5Awrite(a.get(), type, data), where, "cannot write attribute");
  });
}

Handle vector_space(std::size_t n, const std::string& where) {
  const hsize_t d = n;
  return checked(H5Screate_simple(1, &d, nullptr), H5Sclose, where, "cannot create dataspace");
}

Handle open_attr(const Object& obj, const std::string& name) {
  const std::string where = attr_where(obj, name);
  if (H5Aexists(obj.id(), name.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw H5Error(where + ": missing");
  }
  return checked(H5Aopen(obj.id(), name.c_str(), H5P_DEFAULT), H5Aclose, where, "cannot open");
}

hssize_t attr_points(const Handle& a, const std::string& where) {
  Handle s = checked(H5Aget_space(a.get()), H5Sclose, where, "no dataspace");
  return H5Sget_simple_extent_npoints(s.get());
}

// Reads a string attribute of any shape, fixed-length or variable-length.
std::vector<std::string> read_strings(const Object& obj, const std::string& name) {
  return agreed(obj.comm(), [&] {
    const std::string where = attr_where(obj, name);
    Handle a = open_attr(obj, name);
    Handle t = checked(H5Aget_type(a.get()), H5Tclose, where, "no datatype");
    if (H5Tget_class(t.get()) != H5T_STRING) throw H5Error(where + ": not a string");
    const auto n = static_cast<std::size_t>(attr_points(a, where));
    std::vector<std::string> out;
    if (H5Tis_variable_str(t.get()) > 0) {
      Handle mt = checked(H5Tcopy(H5T_C_S1), H5Tclose, where, "cannot copy type");
      check(H5Tset_size(mt.get(), H5T_VARIABLE), where, "cannot size type");
      std::vector<char*> ptrs(n, nullptr);
      check(H5Aread(a.get(), mt.get(), ptrs.data()), where, "cannot read");
      for (char* p : ptrs) {
        out.emplace_back(p ? p : "");
        H5free_memory(p);
      }
      return out;
    }
    const std::size_t size = H5Tget_size(t.get());
    std::vector<char> buf(n * size + 1, '\0');
    check(H5Aread(a.get(), t.get(), buf.data()), where, "cannot read");
    for (std::size_t k = 0; k < n; ++k) {
      const char* s = buf.data() + k * size;
      out.emplace_back(s, strnlen(s, size));
    }
    return out;
  });
}

template <class T>
std::vector<T> read_numbers(const Object& obj, const std::string& name, H5T_class_t want) {
  return agreed(obj.comm(), [&] {
    const std::string where = attr_where(obj, name);
    Handle a = open_attr(obj, name);
    Handle t = checked(H5Aget_type(a.get()), H5Tclose, where, "no datatype");
    const H5T_class_t c = H5Tget_class(t.get());
    if (c != want && !(want == H5T_FLOAT && c == H5T_INTEGER))
      throw H5Error(where + (want == H5T_FLOAT ? ": not a number" : ": not an integer"));
    std::vector<T> out(static_cast<std::size_t>(attr_points(a, where)));
    check(H5Aread(a.get(), native_type<T>(), out.data()), where, "cannot read");
    return out;
  });
}

template <class T>
T read_one(const Object& obj, const std::string& name, H5T_class_t want) {
  const std::vector<T> v = read_numbers<T>(obj, name, want);
  if (v.size() != 1) throw H5Error(attr_where(obj, name) + ": expected a single value");
  return v[0];
}
} // namespace

void write_attr(const Object& obj, const std::string& name, const std::string& value) {
  Handle t = string_type(value.size());
  std::vector<char> buf(value.size() + 1, '\0');
  std::memcpy(buf.data(), value.data(), value.size());
  write_attr_raw(obj, name, t.get(), scalar_space().get(), buf.data());
}

void write_attr(const Object& obj, const std::string& name, const std::vector<std::string>& v) {
  std::size_t len = 0;
  for (const std::string& s : v) len = std::max(len, s.size());
  Handle t = string_type(len);
  std::vector<char> buf(v.size() * (len + 1) + 1, '\0');
  for (std::size_t k = 0; k < v.size(); ++k)
    std::memcpy(&buf[k * (len + 1)], v[k].data(), v[k].size());
  write_attr_raw(obj, name, t.get(), vector_space(v.size(), attr_where(obj, name)).get(),
                 buf.data());
}

void write_attr(const Object& obj, const std::string& name, double value) {
  write_attr_raw(obj, name, H5T_NATIVE_DOUBLE, scalar_space().get(), &value);
}

void write_attr(const Object& obj, const std::string& name, std::int64_t value) {
  write_attr_raw(obj, name, H5T_NATIVE_INT64, scalar_space().get(), &value);
}

void write_attr(const Object& obj, const std::string& name, const std::vector<double>& value) {
  write_attr_raw(obj, name, H5T_NATIVE_DOUBLE,
                 vector_space(value.size(), attr_where(obj, name)).get(), value.data());
}

void write_attr(const Object& obj, const std::string& name, const std::vector<std::int32_t>& v) {
  write_attr_raw(obj, name, H5T_NATIVE_INT32, vector_space(v.size(), attr_where(obj, name)).get(),
                 v.data());
}

bool has_attr(const Object& obj, const std::string& name) {
  const htri_t e = H5Aexists(obj.id(), name.c_str());
  if (e < 0) H5Eclear2(H5E_DEFAULT);
  return e > 0;
}

std::string read_attr_string(const Object& obj, const std::string& name) {
  const std::vector<std::string> v = read_strings(obj, name);
  if (v.size() != 1) throw H5Error(attr_where(obj, name) + ": expected a single string");
  return v[0];
}

std::vector<std::string> read_attr_strings(const Object& obj, const std::string& name) {
  return read_strings(obj, name);
}

double read_attr_double(const Object& obj, const std::string& name) {
  return read_one<double>(obj, name, H5T_FLOAT);
}

std::int64_t read_attr_int(const Object& obj, const std::string& name) {
  return read_one<std::int64_t>(obj, name, H5T_INTEGER);
}

std::vector<double> read_attr_doubles(const Object& obj, const std::string& name) {
  return read_numbers<double>(obj, name, H5T_FLOAT);
}

std::vector<std::int64_t> read_attr_ints(const Object& obj, const std::string& name) {
  return read_numbers<std::int64_t>(obj, name, H5T_INTEGER);
}

} // namespace segdem::h5
