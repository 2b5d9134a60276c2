// Whole-file reads (plain and gzip, by content), their limits and errors, and atomic writes.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

#include "catf/common/csv.h"
#include "catf/common/file_io.h"
#include "gzip_support.h"
#include "test_support.h"

namespace catf {
namespace {

using test::gzip;

TEST(ReadFile, PlainAndGzipByContentWhateverTheName) {
  const auto dir = test::temp_dir("read_file");
  const std::string text = "track_id,frame_id,x,y\n1,1,0.5,2\n";
  test::write_text(dir / "plain.csv", text);
  test::write_text(dir / "packed.csv.gz", gzip(text));
  test::write_text(dir / "packed_without_suffix.csv", gzip(text));
  EXPECT_EQ(read_file((dir / "plain.csv").string()), text);
  EXPECT_EQ(read_file((dir / "packed.csv.gz").string()), text);
  EXPECT_EQ(read_file((dir / "packed_without_suffix.csv").string()), text);
  // Concatenated members read as one stream, as gzip -d does.
  test::write_text(dir / "two.gz", gzip("a,b\n") + gzip("1,2\n"));
  EXPECT_EQ(read_file((dir / "two.gz").string()), "a,b\n1,2\n");
  // Binary formats of catf's own are read as they are.
  EXPECT_EQ(read_file((dir / "packed.csv.gz").string(), {std::size_t{1} << 20, "index file", false}), gzip(text));
  std::filesystem::remove_all(dir);
}

TEST(ReadFile, TruncatedOrCorruptGzipIsAnErrorNamingTheFile) {
  const auto dir = test::temp_dir("read_gz_bad");
  std::string packed = gzip(std::string(10000, 'x') + "end\n");
  test::write_text(dir / "cut.gz", packed.substr(0, packed.size() / 2));
  test::expect_error<Error>([&] { read_file((dir / "cut.gz").string()); }, {"cut.gz", "truncated gzip stream"});
  packed[packed.size() / 2] ^= 0x5a;
  packed[packed.size() / 2 + 1] ^= 0x33;
  test::write_text(dir / "bad.gz", packed);
  test::expect_error<Error>([&] { read_file((dir / "bad.gz").string()); }, {"bad.gz", "gzip"});
  test::write_text(dir / "tail.gz", gzip("ok\n") + "garbage");
  test::expect_error<Error>([&] { read_file((dir / "tail.gz").string()); }, {"tail.gz", "after the gzip stream"});
  std::filesystem::remove_all(dir);
}

TEST(ReadFile, TheLimitAppliesToDecompressedBytesAndStopsEarly) {
  const auto dir = test::temp_dir("read_gz_bomb");
  // 64 MiB of zeros compress to about 64 KiB; a 1 MiB limit refuses it after about 2 MiB of output.
  test::write_text(dir / "bomb.csv.gz", gzip(std::string(std::size_t{64} << 20, '0')));
  EXPECT_LT(std::filesystem::file_size(dir / "bomb.csv.gz"), std::size_t{1} << 20);
  test::expect_error<Error>([&] { read_file((dir / "bomb.csv.gz").string(), {std::size_t{1} << 20, "tracks file"}); },
                            {"bomb.csv.gz", "tracks file is larger than the 1 MiB limit once decompressed"});
  test::write_text(dir / "big.csv", std::string(2000, 'x'));
  test::expect_error<Error>([&] { read_file((dir / "big.csv").string(), {1000, "points file"}); },
                            {"big.csv", "points file is larger than the 1000 bytes limit"});
  std::filesystem::remove_all(dir);
}

// Sets an environment variable for one scope.
struct ScopedEnv {
  ScopedEnv(const char* name, const char* value) : name_(name) { ::setenv(name, value, 1); }
  ~ScopedEnv() { ::unsetenv(name_); }
  const char* name_;
};

TEST(ReadFile, AControlByteInTextIsRefusedWhereItIsRead) {
  const auto dir = test::temp_dir("read_text_bytes");
  // The XML bomb's shape: a valid start, then NUL bytes (here inside a comment), gzip or plain.
  const std::string start = "<?xml version=\"1.0\"?>\n<osm>\n<!-- ";
  test::write_text(dir / "nul.osm.gz", gzip(start + std::string(std::size_t{32} << 20, '\0') + " -->\n</osm>\n"));
  test::write_text(dir / "nul.osm", start + std::string(100, '\0'));
  for (const char* name : {"nul.osm.gz", "nul.osm"})
    test::expect_error<Error>([&] { read_file((dir / name).string(), text_input("map", false)); },
                              {name, "byte 33 (line 3) is 0x00 (NUL)", "not a text file"});
  test::write_text(dir / "bell.csv", "x,y\n1,\a2\n");
  test::expect_error<Error>([&] { read_file((dir / "bell.csv").string(), text_input("points file", true)); },
                            {"bell.csv", "byte 6 (line 2) is 0x07"});
  // Tabs, carriage returns, form feeds and bytes of UTF-8 are text; binary reads check nothing.
  const std::string fine = "x\ty\r\n\f\xC3\xA9,1\n";
  test::write_text(dir / "fine.csv", fine);
  EXPECT_EQ(read_file((dir / "fine.csv").string(), text_input("points file", true)), fine);
  EXPECT_EQ(read_file((dir / "nul.osm").string()), start + std::string(100, '\0'));
  std::filesystem::remove_all(dir);
}

TEST(ReadFile, ALineLongerThanTheLimitIsRefusedOnceItPassesIt) {
  const auto dir = test::temp_dir("read_long_line");
  // The CSV bomb's shape: a header, then one endless line of spaces.
  test::write_text(dir / "spaces.csv.gz", gzip("x,y\n" + std::string(std::size_t{16} << 20, ' ')));
  test::expect_error<Error>([&] { read_file((dir / "spaces.csv.gz").string(), text_input("points file", true)); },
                            {"spaces.csv.gz", "line 2 is longer than the 1 MiB limit for a line", "CATF_MAX_LINE_BYTES"});
  {
    const ScopedEnv env("CATF_MAX_LINE_BYTES", "10");
    test::write_text(dir / "short.csv", "x,y\n1,2\n" + std::string(11, '3') + "\n");
    test::expect_error<Error>([&] { read_file((dir / "short.csv").string(), text_input("points file", true)); },
                              {"short.csv", "line 3 is longer than the 10 bytes limit"});
    test::write_text(dir / "ok.csv", "x,y\n" + std::string(10, '3') + "\n" + std::string(10, '4'));
    EXPECT_NO_THROW(read_file((dir / "ok.csv").string(), text_input("points file", true)));
    // Formats whose lines may be long (JSON, XML) have no line limit.
    EXPECT_NO_THROW(read_file((dir / "short.csv").string(), text_input("map", false)));
  }
  {
    const ScopedEnv env("CATF_MAX_LINE_BYTES", "ten");
    test::expect_error<Error>([] { max_line_bytes(); }, {"CATF_MAX_LINE_BYTES=ten", "not a positive number"});
  }
  std::filesystem::remove_all(dir);
}

TEST(ReadFile, ABombIsRefusedByItsCompressionRatioFarBelowTheSizeLimit) {
  const auto dir = test::temp_dir("read_ratio");
  // 96 MiB of newlines compress about 1,000 times; real text 5 to 25 times.
  test::write_text(dir / "bomb.osm.gz", gzip("<osm>\n" + std::string(std::size_t{96} << 20, '\n') + "</osm>\n"));
  test::expect_error<Error>([&] { read_file((dir / "bomb.osm.gz").string(), text_input("map", false)); },
                            {"bomb.osm.gz", "decompresses to more than 200 times its compressed size", "CATF_MAX_GZIP_RATIO"});
  {
    const ScopedEnv env("CATF_MAX_GZIP_RATIO", "0");  // no ratio limit: the size limit still holds
    EXPECT_EQ(read_file((dir / "bomb.osm.gz").string(), text_input("map", false)).size(), (std::size_t{96} << 20) + 13);
  }
  // Under 64 MiB of output the ratio is not judged: small files may compress well.
  const std::string small = "x,y\n" + std::string(std::size_t{8} << 20, '\n');
  test::write_text(dir / "small.csv.gz", gzip(small));
  EXPECT_EQ(read_file((dir / "small.csv.gz").string(), text_input("points file", true)), small);
  std::filesystem::remove_all(dir);
}

TEST(ReadFile, ReadHeadDecodesOnlyTheStart) {
  const auto dir = test::temp_dir("read_head");
  const std::string text = "track_id,frame_id\n" + std::string(std::size_t{4} << 20, '1');
  test::write_text(dir / "t.csv.gz", gzip(text));
  test::write_text(dir / "t.csv", text);
  for (const char* name : {"t.csv.gz", "t.csv"}) {
    EXPECT_EQ(read_head((dir / name).string(), 17), "track_id,frame_id");
    // Under a limit that the whole file passes: the head is all that is decoded.
    EXPECT_EQ(read_head((dir / name).string(), 5, {std::size_t{1} << 20, "tracks file"}), "track");
  }
  test::write_text(dir / "tiny.csv", "ab");
  EXPECT_EQ(read_head((dir / "tiny.csv").string(), 512), "ab");
  std::filesystem::remove_all(dir);
}

TEST(ReadFile, DirectoryAndMissingFileAreClearErrors) {
  const auto dir = test::temp_dir("read_dir");
  test::expect_error<Error>([&] { read_file(dir.string(), {std::size_t{1} << 20, "map"}); },
                            {dir.string(), "is a directory, not a map"});
  test::expect_error<Error>([&] { read_file((dir / "nothing.osm").string(), {std::size_t{1} << 20, "map"}); },
                            {"nothing.osm", "cannot open the map", "No such file"});
  std::filesystem::remove_all(dir);
}

TEST(WriteFileAtomically, ReplacesTheFileAndLeavesNoTemporary) {
  const auto dir = test::temp_dir("atomic");
  const std::string path = (dir / "out.csv").string();
  write_file_atomically(path, "old\n");
  write_file_atomically(path, "new\n");
  EXPECT_EQ(read_file(path), "new\n");
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);
  test::expect_error<Error>([&] { write_file_atomically((dir / "no" / "such" / "dir.csv").string(), "x"); },
                            {"dir.csv", "cannot write"});
  std::filesystem::remove_all(dir);
}

TEST(WriteFileAtomically, ANameNearTheSystemLimitStillWrites) {
  const auto dir = test::temp_dir("atomic_long");
  const std::string path = (dir / (std::string(250, 'a') + ".csv")).string();  // 254 bytes, under 255
  write_file_atomically(path, "x\n");
  EXPECT_EQ(read_file(path), "x\n");
  std::filesystem::remove_all(dir);
}

TEST(WriteFileAtomically, ASymbolicLinkIsFollowedAndStays) {
  namespace fs = std::filesystem;
  const auto dir = test::temp_dir("atomic_link");
  fs::create_directory(dir / "models");
  write_file_atomically((dir / "models" / "v1.txt").string(), "v1\n");
  fs::create_symlink("models/v1.txt", dir / "current");  // relative to the link's directory
  fs::create_symlink(dir / "current", dir / "chain");    // a link to a link
  write_file_atomically((dir / "chain").string(), "v2\n");
  EXPECT_TRUE(fs::is_symlink(dir / "chain"));
  EXPECT_TRUE(fs::is_symlink(dir / "current"));
  EXPECT_EQ(read_file((dir / "models" / "v1.txt").string()), "v2\n");
  fs::create_symlink("models/new.txt", dir / "dangling");  // a link to nothing yet: its target is made
  write_file_atomically((dir / "dangling").string(), "n\n");
  EXPECT_EQ(read_file((dir / "models" / "new.txt").string()), "n\n");
  fs::create_symlink("loop_b", dir / "loop_a");
  fs::create_symlink("loop_a", dir / "loop_b");
  test::expect_error<Error>([&] { write_file_atomically((dir / "loop_a").string(), "x"); },
                            {"loop_a", "symbolic links"});
  std::filesystem::remove_all(dir);
}

// The names of the temporary files in `dir`.
std::vector<std::string> temporaries(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) names.push_back(e.path().filename().string());
  return names;
}

TEST(WriteFileAtomically, ASignalDuringAWriteLeavesNoTemporaryAndTheOldFile) {
  const auto dir = test::temp_dir("atomic_signal");
  const std::string path = (dir / "out.bin").string();
  const std::string data(std::size_t{16} << 20, 'x');
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // writes the same file again and again until the signal
    remove_partial_writes_on_signals();
    for (;;) write_file_atomically(path, data);
  }
  // Once a write has finished and the next one's temporary file exists, end the child.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  bool seen = false;
  while (!seen && std::chrono::steady_clock::now() < deadline) {
    seen = std::filesystem::exists(path) && !temporaries(dir).empty();
    if (!seen) std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  ::kill(child, SIGTERM);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(seen) << "no write in progress seen within 60 s";
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGTERM);  // ended as the signal would have ended it
  EXPECT_TRUE(temporaries(dir).empty()) << temporaries(dir)[0];
  EXPECT_EQ(std::filesystem::file_size(path), data.size());  // the last finished write, whole
  std::filesystem::remove_all(dir);
}

TEST(WriteFileAtomically, RemovePartialWritesLeavesFinishedFiles) {
  const auto dir = test::temp_dir("atomic_remove");
  const std::string path = (dir / "done.csv").string();
  write_file_atomically(path, "x\n");
  remove_partial_writes();  // no write in progress: nothing to remove
  EXPECT_EQ(read_file(path), "x\n");
  EXPECT_TRUE(temporaries(dir).empty());
  std::filesystem::remove_all(dir);
}

TEST(WriteFileAtomically, TheNextWriteRemovesTheTemporariesOfAKilledWriter) {
  const auto dir = test::temp_dir("atomic_stale");
  const pid_t child = ::fork();  // a process that is gone once waited for, as after SIGKILL
  ASSERT_GE(child, 0);
  if (child == 0) ::_exit(0);
  ASSERT_EQ(::waitpid(child, nullptr, 0), child);
  const std::string dead = ".out.csv.tmp." + std::to_string(child) + ".0.12345";
  const std::string live = ".out.csv.tmp." + std::to_string(::getppid()) + ".0.12345";  // a running process's
  const std::string other = ".other.csv.tmp." + std::to_string(child) + ".0.12345";     // another file's
  for (const std::string& name : {dead, live, other}) test::write_text(dir / name, "partial");
  write_file_atomically((dir / "out.csv").string(), "x\n");
  EXPECT_FALSE(std::filesystem::exists(dir / dead));
  EXPECT_TRUE(std::filesystem::exists(dir / live));
  EXPECT_TRUE(std::filesystem::exists(dir / other));
  EXPECT_EQ(read_file((dir / "out.csv").string()), "x\n");
  std::filesystem::remove_all(dir);
}

TEST(FileStem, DropsTheExtensionAndACompressionSuffix) {
  EXPECT_EQ(file_stem("a/b/vehicle_tracks_000.csv.gz"), "vehicle_tracks_000");
  EXPECT_EQ(file_stem("a/b/vehicle_tracks_000.csv"), "vehicle_tracks_000");
  EXPECT_EQ(file_stem("scene.zarr/"), "scene");
}

TEST(Csv, ByteOrderMarkIsSkippedAndColumnNamesIgnoreCase) {
  csv::CsvReader reader("\xEF\xBB\xBFX,Y,Track_ID\n1,2,a\n", "points.csv");
  std::vector<std::string_view> header;
  ASSERT_TRUE(reader.next(header));
  EXPECT_EQ(header[0], "X");  // no invisible character left in front
  EXPECT_EQ(csv::column(header, "x"), 0u);
  EXPECT_EQ(csv::column(header, "y"), 1u);
  EXPECT_EQ(csv::column(header, "track_id"), 2u);
  EXPECT_EQ(csv::column(header, "z"), std::string::npos);
}

TEST(Csv, StrictNumbers) {
  long long i = 0;
  double d = 0;
  EXPECT_TRUE(csv::parse_int("+12", i));
  EXPECT_EQ(i, 12);
  EXPECT_FALSE(csv::parse_int("12.0", i));
  EXPECT_TRUE(csv::parse_integral("12.0", i));  // pandas writes int columns with gaps so
  EXPECT_FALSE(csv::parse_integral("12.5", i));
  EXPECT_FALSE(csv::parse_double("1.5x", d));
  EXPECT_FALSE(csv::parse_double("", d));
}

}  // namespace
}  // namespace catf
