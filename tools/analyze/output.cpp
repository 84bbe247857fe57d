#include "output.hpp"

#include "frame.hpp"

#include <filesystem>
#include <fstream>

namespace segdem::analyze {

namespace fs = std::filesystem;

void check_output(const std::string& dir, const std::vector<std::string>& names, bool overwrite) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw InputError("-o '" + dir + "' exists and is not a folder");
  if (!overwrite)
    for (const std::string& n : names)
      if (fs::exists(fs::path(dir) / n, ec))
        throw InputError("'" + (fs::path(dir) / n).string() +
                         "' exists: an earlier analysis is never replaced; pass --overwrite to "
                         "replace it, or choose another folder with -o");
}

void create_output(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw std::runtime_error("cannot create the output folder '" + dir + "': " + ec.message());
}

void write_file(const std::string& dir, const std::string& name, const std::string& text) {
  const fs::path path = fs::path(dir) / name;
  const fs::path part = fs::path(dir) / (name + ".part");
  {
    std::ofstream out(part, std::ios::binary);
    out << text;
    out.close();
    if (!out) {
      std::error_code ec;
      fs::remove(part, ec);
      throw std::runtime_error("cannot write '" + path.string() + "' (disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(part, path, ec);
  if (ec)
    throw std::runtime_error("cannot rename '" + part.string() + "' to '" + path.string() +
                             "': " + ec.message());
}

} // namespace segdem::analyze
