// The checkpoint journal: finished rows appended as they arrive, so that an interrupted
// render can resume with only the missing rows.
//
// Layout: three text lines, then fixed-size binary records.
//   rowtrace-journal 1
//   width=W height=H
//   settings=<the settings line: scene hash, size, aa, depth, seed, step, koef, ...>
//   record: "ROW1" | int32 row | uint64 FNV-1a of row and payload | W RGB floats | W origins
// A record cut short or failing its checksum (the process died while writing it) ends the
// journal; reopening for a resume truncates it there and appends after the last good row.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/color.h"
#include "interp/interpolator.h"

namespace rowtrace {

struct JournalRow {
  int row = 0;
  std::vector<RGB> colors;
  std::vector<PixelOrigin> origins;
};

struct JournalContents {
  int width = 0, height = 0;
  std::string settings;
  std::vector<JournalRow> rows;  // in the order written; a row may repeat (the last wins)
  size_t valid_bytes = 0;        // header and whole, intact records
};

std::string JournalHeader(const std::string& settings, int width, int height);
std::string JournalRecord(int row, const RGB* colors, const PixelOrigin* origins, int width);
// Throws UsageError naming `path` when the bytes are not a journal.
JournalContents ParseJournal(const std::string& bytes, const std::string& path);

// The bytes of the journal at `path`, for ParseJournal. What is not a plain file, does not
// start as a journal does, or is larger than `most_bytes`, is refused (UsageError) before
// it is read: a device or a stray file of gigabytes named by --checkpoint ran out of memory.
std::string ReadJournalBytes(const std::string& path, uint64_t most_bytes);
// The most bytes a journal of a width x height image can hold.
uint64_t MostJournalBytes(int width, int height);
// The settings line of the journal at `path` from its header alone; empty if there is no
// readable journal there.
std::string JournalSettingsAt(const std::string& path);

class Journal {
 public:
  // Starts a fresh journal at `path` (replacing any file there), header written and synced.
  static std::unique_ptr<Journal> Create(const std::string& path, const std::string& settings,
                                         int width, int height);
  // Reopens `path` for a resume: throws UsageError when it is missing, not a journal, or
  // was written for other settings or another size. Returns the rows it holds.
  static std::unique_ptr<Journal> Resume(const std::string& path, const std::string& settings,
                                         int width, int height, JournalContents* contents);
  ~Journal();

  // Appends one row. Data reaches the file at once (surviving the death of this process)
  // and is fsynced at most every 100 ms, and by Sync().
  void Append(int row, const RGB* colors, const PixelOrigin* origins);
  void Sync();

 private:
  Journal(std::string path, int fd, int width);
  std::string path_;
  int fd_;
  int width_;
  double last_sync_ = 0;
};

}  // namespace rowtrace
