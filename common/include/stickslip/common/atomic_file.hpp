#pragma once
// Files are written to a temporary beside the target, fsync'd, then renamed over it, so a crash
// leaves the old file or the new one, never half of either.
#include <filesystem>
#include <string_view>

namespace stickslip {

void write_file_atomic(const std::filesystem::path& path, std::string_view contents);

// A directory filled under a temporary name and renamed into place when commit() is called;
// destroyed without commit, it removes itself.
class AtomicDir {
 public:
  explicit AtomicDir(std::filesystem::path final_path);
  ~AtomicDir();
  AtomicDir(const AtomicDir&) = delete;
  AtomicDir& operator=(const AtomicDir&) = delete;
  const std::filesystem::path& staging() const { return staging_; }
  void commit();

 private:
  std::filesystem::path final_, staging_;
  bool committed_ = false;
};

}  // namespace stickslip
