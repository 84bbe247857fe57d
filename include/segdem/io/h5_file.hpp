// Small RAII layer over the HDF5 C API for io/ and tools/. Every call is checked; a failure
// throws H5Error whose message names the file and the object ("'snap.h5' /particles/all/id:
// cannot read dataset (HDF5: ...)"). HDF5's own error printing is switched off.
//
// On a file opened collectively (create_parallel, open_parallel_read) every call below that
// touches it is also a collective decision: after the call each rank tells the others whether
// it failed, and if any rank failed, every rank throws the same H5Error (the lowest failing
// rank's message, "on rank k"). So a write that fails on one rank only (disk full, quota, an I/O
// error) stops every rank at the same call, and none is left waiting in the next collective
// (H5Dwrite, H5Fclose). Every rank must make the same sequence of calls on such a file.
//
// Test-only fault injection: SEGDEM_TEST_FAIL_WRITE=RANK:NAME[:NTH] makes the NTH (default 1)
// write_rows on a dataset whose path ends in NAME fail on rank RANK of MPI_COMM_WORLD after the
// real H5Dwrite (as an I/O error reported there would); NAME "@close" fails the NTH close_file
// of a parallel file being written instead. For the write-failure tests; never set it in a real
// run.
#pragma once

#include "segdem/particle_fields.hpp"

#include <cstdint>
#include <hdf5.h>
#include <mpi.h>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace segdem::h5 {

class H5Error : public std::runtime_error {
public:
  explicit H5Error(const std::string& what, bool collective = false)
      : std::runtime_error(what), collective_(collective) {}
  // Thrown on every rank alike: the agreed outcome of a call on a collectively opened file.
  bool collective() const { return collective_; }

private:
  bool collective_ = false;
};

// Stops HDF5 from printing its error stack to stderr (idempotent, cheap).
void silence_errors();
// The most specific message on HDF5's current error stack ("" if none), then clears the stack.
std::string last_error();

// Owns one hid_t and closes it with the matching H5*close.
class Handle {
public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), close_(o.close_) {}
  Handle& operator=(Handle&& o) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { reset(); }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void reset();
  // Closes now and reports a failure (a destructor cannot); used for files, where the close
  // writes the metadata.
  herr_t close();

private:
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

// Throws H5Error("<where>: <what> (HDF5: ...)") if id < 0, else wraps it.
Handle checked(hid_t id, Handle::Closer close, const std::string& where, const std::string& what);
void check(herr_t status, const std::string& where, const std::string& what);

// A file, group or dataset together with the names used in messages.
class Object {
public:
  Object() = default;
  Object(Handle h, std::string file, std::string path, MPI_Comm comm = MPI_COMM_NULL)
      : h_(std::move(h)), file_(std::move(file)), path_(std::move(path)), comm_(comm) {}
  hid_t id() const { return h_.get(); }
  // The communicator of a collectively opened file (and its groups and datasets), else
  // MPI_COMM_NULL.
  MPI_Comm comm() const { return comm_; }
  bool valid() const { return h_.valid(); }
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; } // HDF5 path inside the file, "/" for root
  std::string where() const;                        // "'file' /path"
  std::string child_path(const std::string& name) const;
  Handle& handle() { return h_; }

private:
  Handle h_;
  std::string file_;
  std::string path_;
  MPI_Comm comm_ = MPI_COMM_NULL;
};

// Files. create_parallel is collective over comm (MPI-IO driver, collective metadata).
Object create_parallel(const std::string& path, MPI_Comm comm);
Object create_serial(const std::string& path); // truncates an existing file
Object open_read(const std::string& path);     // clear errors for missing / non-HDF5 / truncated
// Collective over comm: every rank opens the file read-only through MPI-IO (collective metadata
// reads), with open_read's checks and messages.
Object open_parallel_read(const std::string& path, MPI_Comm comm);
void close_file(Object& file); // checked H5Fclose

// Groups and links. `name` may contain '/' (intermediate groups are created).
Object create_group(const Object& parent, const std::string& name);
Object open_group(const Object& parent, const std::string& name);
bool exists(const Object& parent, const std::string& name); // every component of the path
void hard_link(const Object& target, const Object& parent, const std::string& name);
std::vector<std::string> children(const Object& group); // link names, in name order

// Native HDF5 type of T.
template <class T>
hid_t native_type();
template <>
inline hid_t native_type<double>() {
  return H5T_NATIVE_DOUBLE;
}
template <>
inline hid_t native_type<std::int64_t>() {
  return H5T_NATIVE_INT64;
}
template <>
inline hid_t native_type<std::int32_t>() {
  return H5T_NATIVE_INT32;
}

// The stored (little-endian) and native HDF5 types of a registry element type.
hid_t file_type(ElementType t);
hid_t native_type(ElementType t);

// Dataset creation. A dcpl of H5P_DEFAULT gives contiguous storage with no fill writes.
Object create_dataset(const Object& parent, const std::string& name, hid_t type,
                      const std::vector<hsize_t>& dims, hid_t dcpl = H5P_DEFAULT);
Object open_dataset(const Object& parent, const std::string& name);
std::vector<hsize_t> dims(const Object& dataset);
std::string dims_string(const std::vector<hsize_t>& d); // "[5,3]"
// Class of the stored type (H5T_INTEGER, H5T_FLOAT, ...) and its size in bytes.
std::pair<H5T_class_t, std::size_t> type_info(const Object& dataset);

// Writes the block [offset, offset + count) of the first axis (all of the other axes) from
// `data` (contiguous, count * row_size values). count == 0 selects nothing, so an empty rank can
// join a collective write. dxpl: H5P_DEFAULT or a collective transfer list.
void write_rows(const Object& dataset, hid_t mem_type, hsize_t offset, hsize_t count,
                const void* data, hid_t dxpl = H5P_DEFAULT);
// Reads rows [offset, offset + count) into `data`; dxpl as for write_rows.
void read_rows(const Object& dataset, hid_t mem_type, hsize_t offset, hsize_t count, void* data,
               hid_t dxpl = H5P_DEFAULT);
// Reads a whole dataset of T, checking that it has `expected_dims` (if not empty).
template <class T>
std::vector<T> read_all(const Object& dataset, const std::vector<hsize_t>& expected_dims = {});

// Property list for collective (or independent) MPI-IO transfers.
Handle collective_transfer(bool collective = true);

// Attributes (on a file, group or dataset). Strings are fixed-length, null-terminated UTF-8
// (parallel HDF5 cannot write variable-length data collectively).
void write_attr(const Object& obj, const std::string& name, const std::string& value);
void write_attr(const Object& obj, const std::string& name, const std::vector<std::string>& v);
void write_attr(const Object& obj, const std::string& name, double value);
void write_attr(const Object& obj, const std::string& name, std::int64_t value);
void write_attr(const Object& obj, const std::string& name, const std::vector<double>& value);
void write_attr(const Object& obj, const std::string& name, const std::vector<std::int32_t>& v);
bool has_attr(const Object& obj, const std::string& name);
std::string read_attr_string(const Object& obj, const std::string& name);
std::vector<std::string> read_attr_strings(const Object& obj, const std::string& name);
double read_attr_double(const Object& obj, const std::string& name);
std::int64_t read_attr_int(const Object& obj, const std::string& name);
std::vector<double> read_attr_doubles(const Object& obj, const std::string& name);
std::vector<std::int64_t> read_attr_ints(const Object& obj, const std::string& name);

// A fixed-length string stored as a scalar dataset (e.g. /parameters/deck).
std::string read_string_dataset(const Object& dataset);
// Type and dataspace of a scalar fixed-length string of text.size() bytes (at least 1).
Handle string_type(std::size_t length);
Handle scalar_space();

} // namespace segdem::h5
