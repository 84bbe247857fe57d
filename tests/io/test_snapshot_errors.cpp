// read_snapshot on damaged or foreign files: each must throw a clear message naming the file
// (and the object), never crash or return garbage.
#include "io_test_util.hpp"
#include "segdem/io/h5_file.hpp"

#include <fstream>
#include <gtest/gtest.h>

namespace segdem {
namespace {

class SnapshotErrors : public ::testing::Test {
protected:
  void SetUp() override {
    dir_ = test::scratch_dir(self_, "errors");
    good_ = dir_ + "/good.h5";
    Particles p;
    for (int k = 0; k < 200; ++k) test::push(p, test::synthetic(k));
    p.n_owned = p.size();
    write_snapshot(self_, good_, p, test::sample_meta(10, 0.25));
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // The message read_snapshot throws for `path` ("" if it does not throw).
  static std::string error_of(const std::string& path) {
    try {
      read_snapshot(path);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  }

  std::string copy(const std::string& name) {
    const std::string path = dir_ + "/" + name;
    std::filesystem::copy_file(good_, path);
    return path;
  }

  // Opens a copy of the good snapshot for editing with the raw HDF5 API.
  std::string edit(const std::string& name, void (*change)(const h5::Object& root, hid_t f)) {
    const std::string path = copy(name);
    h5::Object root(h5::Handle(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose), path,
                    "/");
    EXPECT_GE(root.id(), 0);
    change(root, root.id());
    h5::close_file(root);
    return path;
  }

  Comm self_{MPI_COMM_SELF};
  std::string dir_, good_;
};

TEST_F(SnapshotErrors, GoodFileReads) {
  EXPECT_EQ(read_snapshot(good_).size(), 200u);
}

TEST_F(SnapshotErrors, MissingFile) {
  const std::string msg = error_of(dir_ + "/nope.h5");
  EXPECT_NE(msg.find("'" + dir_ + "/nope.h5': no such file"), std::string::npos) << msg;
}

TEST_F(SnapshotErrors, NotHdf5) {
  const std::string path = dir_ + "/notes.h5";
  std::ofstream(path) << "this is a text file, not HDF5\n";
  const std::string msg = error_of(path);
  EXPECT_NE(msg.find("'" + path + "' is not an HDF5 file"), std::string::npos) << msg;
}

TEST_F(SnapshotErrors, TruncatedAtManyLengths) {
  const auto full = std::filesystem::file_size(good_);
  for (double fraction : {0.999, 0.9, 0.5, 0.1}) {
    const std::string path = copy("trunc" + std::to_string(int(fraction * 1000)) + ".h5");
    std::filesystem::resize_file(path, std::uintmax_t(double(full) * fraction));
    const std::string msg = error_of(path);
    EXPECT_NE(msg.find("'" + path + "'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
  }
  for (std::uintmax_t bytes : {0, 4, 100}) { // too short to hold a signature or a superblock
    const std::string path = copy("short" + std::to_string(bytes) + ".h5");
    std::filesystem::resize_file(path, bytes);
    const std::string msg = error_of(path);
    EXPECT_NE(msg.find("'" + path + "'"), std::string::npos) << msg;
  }
}

TEST_F(SnapshotErrors, Hdf5WithoutFormatAttribute) {
  const std::string path = dir_ + "/x.h5";
  {
    h5::Object f = h5::create_serial(path);
    h5::create_group(f, "particles/all");
    h5::close_file(f);
  }
  EXPECT_EQ(error_of(path), "'" + path + "' is not a segdem snapshot (format attribute missing)");
}

TEST_F(SnapshotErrors, ForeignFormatAndVersion) {
  const std::string other = edit("other.h5", [](const h5::Object& root, hid_t) {
    h5::write_attr(root, "format", std::string("segdem-run"));
  });
  EXPECT_NE(error_of(other).find("is not a segdem snapshot (format is 'segdem-run')"),
            std::string::npos)
      << error_of(other);
  const std::string future = edit("future.h5", [](const h5::Object& root, hid_t) {
    h5::write_attr(root, "format_version", std::int64_t(2));
  });
  EXPECT_NE(error_of(future).find("format_version 2 is not supported"), std::string::npos)
      << error_of(future);
}

TEST_F(SnapshotErrors, InconsistentLength) {
  const std::string path = edit("short-velocity.h5", [](const h5::Object&, hid_t f) {
    H5Ldelete(f, "/particles/all/velocity", H5P_DEFAULT);
    const hsize_t d[2] = {199, 3};
    const hid_t s = H5Screate_simple(2, d, nullptr);
    H5Dclose(H5Dcreate2(f, "/particles/all/velocity", H5T_IEEE_F64LE, s, H5P_DEFAULT, H5P_DEFAULT,
                        H5P_DEFAULT));
    H5Sclose(s);
  });
  const std::string msg = error_of(path);
  EXPECT_NE(msg.find("'" + path + "':/particles/all/velocity: shape [199,3], expected [200,3]"),
            std::string::npos)
      << msg;
}

TEST_F(SnapshotErrors, MissingDatasetAndWrongType) {
  const std::string missing = edit("no-omega.h5", [](const h5::Object&, hid_t f) {
    H5Ldelete(f, "/particles/all/omega", H5P_DEFAULT);
  });
  EXPECT_NE(error_of(missing).find("missing dataset /particles/all/omega"), std::string::npos)
      << error_of(missing);
  const std::string typed = edit("float-ids.h5", [](const h5::Object&, hid_t f) {
    H5Ldelete(f, "/particles/all/id", H5P_DEFAULT);
    const hsize_t d[1] = {200};
    const hid_t s = H5Screate_simple(1, d, nullptr);
    H5Dclose(H5Dcreate2(f, "/particles/all/id", H5T_IEEE_F64LE, s, H5P_DEFAULT, H5P_DEFAULT,
                        H5P_DEFAULT));
    H5Sclose(s);
  });
  EXPECT_NE(error_of(typed).find("/particles/all/id: expected integer data"), std::string::npos)
      << error_of(typed);
}

} // namespace
} // namespace segdem
