// Writing extract's files so that nothing lands outside the output folder, whatever the
// archive says (docs/SECURITY.md): every path is opened component by component from the
// folder's descriptor (openat, mkdirat), never through a symbolic link (O_NOFOLLOW), so a
// name cannot climb out ('..', '/') and a link planted in the folder cannot redirect a write.
#pragma once
#include <string>

namespace mocapz::cli {

class OutputFolder {
 public:
  // Opens `folder` (the user's -o folder, or the folder of the user's output file: what the
  // user named is followed as given, links included). Throws std::ios_base::failure if it
  // cannot be opened as a folder.
  explicit OutputFolder(const std::string& folder);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  const std::string& path() const { return path_; }

  // Writes `text` as the file `relative` ('/'-separated) under the folder, creating the
  // sub-folders it names. Throws std::ios_base::failure (exit 5), naming the path and the
  // reason, when `relative` is not a path inside the folder (empty, absolute, an empty, '.'
  // or '..' component), when an existing component is a symbolic link or not a folder, or
  // when the file exists and is not a regular file or has other hard links (writing would
  // change a file elsewhere). Nothing is written then.
  void write(const std::string& relative, const std::string& text) const;

  // Empty if `relative` is a path inside a folder (the structural part of the rule above),
  // else why not.
  static std::string relative_path_problem(const std::string& relative);

 private:
  int fd_ = -1;
  std::string path_;
};

}  // namespace mocapz::cli
