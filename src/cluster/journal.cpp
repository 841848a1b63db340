#include "cluster/journal.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/fnv1a.h"
#include "core/progress.h"

namespace rowtrace {
namespace {

constexpr char kMagic[] = "rowtrace-journal 1";
constexpr char kRecordMagic[4] = {'R', 'O', 'W', '1'};
constexpr size_t kRecordHeader = 16;

size_t RecordBytes(int width) {
  return kRecordHeader + static_cast<size_t>(width) * (sizeof(RGB) + 1);
}

void WriteAll(int fd, const std::string& bytes, const std::string& path) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0)
      throw RuntimeFailure("cannot write the journal " + path + ": " + std::strerror(errno));
    done += static_cast<size_t>(n);
  }
}

}  // namespace

std::string JournalHeader(const std::string& settings, int width, int height) {
  return std::string(kMagic) + "\nwidth=" + std::to_string(width) +
         " height=" + std::to_string(height) + "\nsettings=" + settings + "\n";
}

std::string JournalRecord(int row, const RGB* colors, const PixelOrigin* origins, int width) {
  std::string rec(RecordBytes(width), '\0');
  const size_t color_bytes = static_cast<size_t>(width) * sizeof(RGB);
  const int32_t r = row;
  std::memcpy(rec.data(), kRecordMagic, 4);
  std::memcpy(rec.data() + 4, &r, 4);
  std::memcpy(rec.data() + kRecordHeader, colors, color_bytes);
  if (origins)
    std::memcpy(rec.data() + kRecordHeader + color_bytes, origins, static_cast<size_t>(width));
  uint64_t sum = Fnv1a(rec.data() + 4, 4);
  sum = Fnv1a(rec.data() + kRecordHeader, rec.size() - kRecordHeader, sum);
  std::memcpy(rec.data() + 8, &sum, 8);
  return rec;
}

JournalContents ParseJournal(const std::string& bytes, const std::string& path) {
  JournalContents c;
  const auto bad = [&](const std::string& why) {
    return UsageError(path + " is not a rowtrace journal: " + why);
  };
  size_t at = 0;
  auto line = [&]() {
    const size_t nl = bytes.find('\n', at);
    if (nl == std::string::npos) throw bad("header cut short");
    std::string s = bytes.substr(at, nl - at);
    at = nl + 1;
    return s;
  };
  if (line() != kMagic) throw bad("first line is not '" + std::string(kMagic) + "'");
  const std::string size = line();
  if (std::sscanf(size.c_str(), "width=%d height=%d", &c.width, &c.height) != 2 || c.width < 1 ||
      c.height < 1)
    throw bad("bad size line '" + size + "'");
  const std::string settings = line();
  if (settings.rfind("settings=", 0) != 0) throw bad("no settings line");
  c.settings = settings.substr(9);
  const size_t rec = RecordBytes(c.width);
  const size_t color_bytes = static_cast<size_t>(c.width) * sizeof(RGB);
  while (bytes.size() - at >= rec) {
    const char* p = bytes.data() + at;
    if (std::memcmp(p, kRecordMagic, 4) != 0) break;
    int32_t row;
    uint64_t sum;
    std::memcpy(&row, p + 4, 4);
    std::memcpy(&sum, p + 8, 8);
    if (Fnv1a(p + kRecordHeader, rec - kRecordHeader, Fnv1a(p + 4, 4)) != sum) break;
    if (row < 0 || row >= c.height) break;
    JournalRow r;
    r.row = row;
    r.colors.resize(c.width);
    r.origins.resize(c.width);
    std::memcpy(r.colors.data(), p + kRecordHeader, color_bytes);
    std::memcpy(r.origins.data(), p + kRecordHeader + color_bytes, static_cast<size_t>(c.width));
    c.rows.push_back(std::move(r));
    at += rec;
  }
  c.valid_bytes = at;
  return c;
}

uint64_t MostJournalBytes(int width, int height) {
  // Each row once, and as often again for rows rendered twice, behind a header of a few
  // hundred bytes.
  return (1u << 16) + 2 * static_cast<uint64_t>(height) * RecordBytes(width);
}

namespace {

// The journal at `path` opened for reading, at its start, once it is known to be a plain
// file that starts as a journal does.
std::ifstream OpenJournal(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec) throw UsageError("cannot open the journal " + path + ": " + ec.message());
  if (!std::filesystem::is_regular_file(status))
    throw UsageError(path + " is not a rowtrace journal: not a plain file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UsageError("cannot open the journal " + path + ": " + std::strerror(errno));
  char head[sizeof kMagic] = {};
  in.read(head, sizeof kMagic);
  if (in.gcount() != static_cast<std::streamsize>(sizeof kMagic) ||
      std::memcmp(head, kMagic, sizeof kMagic - 1) != 0 || head[sizeof kMagic - 1] != '\n')
    throw UsageError(path + " is not a rowtrace journal: first line is not '" +
                     std::string(kMagic) + "'");
  in.seekg(0);
  return in;
}

}  // namespace

std::string ReadJournalBytes(const std::string& path, uint64_t most_bytes) {
  std::ifstream in = OpenJournal(path);
  std::error_code ec;
  const uint64_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > most_bytes)
    throw UsageError(path + " is not a journal of this render: " + std::to_string(size) +
                     " bytes, more than its " + std::to_string(most_bytes) + " could be");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string JournalSettingsAt(const std::string& path) {
  try {
    std::ifstream in = OpenJournal(path);
    std::string head(1u << 16, '\0');  // the three header lines, a few hundred bytes
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<size_t>(in.gcount()));
    std::istringstream lines(head);
    std::string line;
    for (int i = 0; i < 3 && std::getline(lines, line); ++i)
      if (line.rfind("settings=", 0) == 0) return line.substr(9);
  } catch (const Error&) {
  }
  return "";
}

Journal::Journal(std::string path, int fd, int width)
    : path_(std::move(path)), fd_(fd), width_(width) {}

Journal::~Journal() {
  if (fd_ >= 0) {
    ::fsync(fd_);
    ::close(fd_);
  }
}

std::unique_ptr<Journal> Journal::Create(const std::string& path, const std::string& settings,
                                         int width, int height) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw UsageError("cannot create the journal " + path + ": " + std::strerror(errno));
  std::unique_ptr<Journal> j(new Journal(path, fd, width));
  WriteAll(fd, JournalHeader(settings, width, height), path);
  j->Sync();
  return j;
}

std::unique_ptr<Journal> Journal::Resume(const std::string& path, const std::string& settings,
                                         int width, int height, JournalContents* contents) {
  *contents = ParseJournal(ReadJournalBytes(path, MostJournalBytes(width, height)), path);
  if (contents->width != width || contents->height != height)
    throw UsageError("the journal " + path + " is of a " + std::to_string(contents->width) + "x" +
                     std::to_string(contents->height) + " image, this render is " +
                     std::to_string(width) + "x" + std::to_string(height));
  if (contents->settings != settings)
    throw UsageError("the journal " + path +
                     " was written with other settings or another scene (journal: " +
                     contents->settings + "; now: " + settings + ")");
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0)
    throw UsageError("cannot open the journal " + path + " for writing: " + std::strerror(errno));
  if (::ftruncate(fd, static_cast<off_t>(contents->valid_bytes)) != 0 ||
      ::lseek(fd, 0, SEEK_END) < 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    throw RuntimeFailure("cannot truncate the journal " + path + ": " + why);
  }
  return std::unique_ptr<Journal>(new Journal(path, fd, width));
}

void Journal::Append(int row, const RGB* colors, const PixelOrigin* origins) {
  WriteAll(fd_, JournalRecord(row, colors, origins, width_), path_);
  if (WallSeconds() - last_sync_ > 0.1) Sync();
}

void Journal::Sync() {
  if (::fsync(fd_) != 0)
    throw RuntimeFailure("cannot sync the journal " + path_ + ": " + std::strerror(errno));
  last_sync_ = WallSeconds();
}

}  // namespace rowtrace
