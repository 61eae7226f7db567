// Outputs the CLI writes (cli.h OutputFiles): nothing planted at a temporary or final name is
// written through, and a failure leaves neither files nor the folders made for them.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <doctest/doctest.h>

#include "cli.h"

using hdmc::cli::Error;
using hdmc::cli::OutputFiles;
using hdmc::cli::write_file_atomic;

namespace {

struct Scratch {
    std::string dir;
    Scratch() {
        char t[] = "/tmp/hdmc-output-files.XXXXXX";
        REQUIRE(mkdtemp(t));
        dir = t;
    }
    ~Scratch() { std::system(("rm -rf '" + dir + "'").c_str()); }
    std::string operator/(const std::string& name) const { return dir + "/" + name; }
};

std::string slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
}

void put(const std::string& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
}

std::set<std::string> names(const std::string& dir) {
    std::set<std::string> n;
    if (DIR* d = opendir(dir.c_str())) {
        while (dirent* e = readdir(d))
            if (std::string(e->d_name) != "." && std::string(e->d_name) != "..")
                n.insert(e->d_name);
        closedir(d);
    }
    return n;
}

bool is_symlink(const std::string& path) {
    struct stat st;
    return lstat(path.c_str(), &st) == 0 && S_ISLNK(st.st_mode);
}

bool exists(const std::string& path) {
    struct stat st;
    return lstat(path.c_str(), &st) == 0;
}

} // namespace

TEST_CASE("write_file_atomic: the content, the mode a plain output gets, no temporary left") {
    Scratch s;
    mode_t old = umask(027);
    write_file_atomic(s / "out.bin", "hello", 5);
    umask(old);
    CHECK(slurp(s / "out.bin") == "hello");
    struct stat st;
    REQUIRE(stat((s / "out.bin").c_str(), &st) == 0);
    CHECK((st.st_mode & 0777) == 0640);
    CHECK(names(s.dir) == std::set<std::string>{"out.bin"});
}

TEST_CASE("write_file_atomic: a symlink at the output is replaced, its target untouched") {
    Scratch s;
    put(s / "victim", "secret");
    REQUIRE(symlink((s / "victim").c_str(), (s / "out.glb").c_str()) == 0);
    write_file_atomic(s / "out.glb", "stream", 6);
    CHECK_FALSE(is_symlink(s / "out.glb"));
    CHECK(slurp(s / "out.glb") == "stream");
    CHECK(slurp(s / "victim") == "secret");
}

TEST_CASE("write_file_atomic: a symlink at the old predictable temporary name is not followed") {
    Scratch s;
    put(s / "victim", "secret");
    const std::string old_name = s / ("out.glb.tmp-" + std::to_string(getpid()));
    REQUIRE(symlink((s / "victim").c_str(), old_name.c_str()) == 0);
    write_file_atomic(s / "out.glb", "stream", 6);
    CHECK(slurp(s / "victim") == "secret");
    CHECK(is_symlink(old_name));
    CHECK(slurp(s / "out.glb") == "stream");
    CHECK(names(s.dir).size() == 3);
}

TEST_CASE("write_file_atomic: a hard link to the old output keeps the old content") {
    Scratch s;
    put(s / "out.bin", "old");
    REQUIRE(link((s / "out.bin").c_str(), (s / "other").c_str()) == 0);
    write_file_atomic(s / "out.bin", "new", 3);
    CHECK(slurp(s / "out.bin") == "new");
    CHECK(slurp(s / "other") == "old");
}

TEST_CASE("write_file_atomic: a failed rename leaves nothing beside the output") {
    Scratch s;
    REQUIRE(mkdir((s / "out.bin").c_str(), 0777) == 0);
    put(s / "out.bin/inside", "x");
    CHECK_THROWS_AS(write_file_atomic(s / "out.bin", "data", 4), Error);
    CHECK(names(s.dir) == std::set<std::string>{"out.bin"});
    CHECK(slurp(s / "out.bin/inside") == "x");
}

TEST_CASE("write_file_atomic: the message names the output") {
    Scratch s;
    const std::string out = s / "missing/out.glb";
    try {
        write_file_atomic(out, "x", 1);
        FAIL("no error");
    } catch (const Error& e) {
        CHECK(std::string(e.what()).find(out) == 0);
    }
}

TEST_CASE("OutputFiles: a long output name still gets a temporary name that fits") {
    Scratch s;
    const std::string name(250, 'n');
    write_file_atomic(s / name, "x", 1);
    CHECK(names(s.dir) == std::set<std::string>{name});
}

TEST_CASE("OutputFiles: without a commit, temporaries and the folders made go away") {
    Scratch s;
    {
        OutputFiles out;
        out.make_folder(s / "new/deeper/frames");
        out.add(s / "new/deeper/frames/1.obj", "v", 1);
        out.add(s / "new/deeper/frames/2.obj", "v", 1);
        CHECK(names(s / "new/deeper/frames").size() == 2); // the temporaries, hidden
    }
    CHECK(names(s.dir).empty());
}

TEST_CASE("OutputFiles: a folder that fails half-way is taken away") {
    Scratch s;
    const std::string out = s / ("new/" + std::string(300, 'a') + "/out");
    {
        OutputFiles files;
        CHECK_THROWS_AS(files.make_folder(out), Error);
    }
    CHECK_FALSE(exists(s / "new"));
}

TEST_CASE("OutputFiles: a commit that fails half-way removes what it renamed") {
    Scratch s;
    REQUIRE(mkdir((s / "b").c_str(), 0777) == 0);
    put(s / "b/inside", "x");
    {
        OutputFiles out;
        out.add(s / "a", "1", 1);
        out.add(s / "b", "2", 1); // a non-empty folder: the rename fails
        out.add(s / "c", "3", 1);
        CHECK_THROWS_AS(out.commit(), Error);
    }
    CHECK(names(s.dir) == std::set<std::string>{"b"});
}

TEST_CASE("OutputFiles: a folder output that is a symlink is refused") {
    Scratch s;
    REQUIRE(mkdir((s / "elsewhere").c_str(), 0777) == 0);
    REQUIRE(symlink((s / "elsewhere").c_str(), (s / "frames").c_str()) == 0);
    OutputFiles out;
    CHECK_THROWS_AS(out.make_folder(s / "frames"), Error);
    CHECK(names(s / "elsewhere").empty());
}

TEST_CASE("write_obj_sequence: an existing folder keeps other files and loses stale frames") {
    Scratch s;
    hdmc::cli::Sequence seq;
    seq.vertex_count = 3;
    seq.frame_count = 2;
    seq.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1};
    seq.indices = {0, 1, 2};
    const std::string dir = s / "frames";
    REQUIRE(mkdir(dir.c_str(), 0777) == 0);
    put(dir + "/1.obj", "old");
    put(dir + "/3.obj", "stale");
    put(dir + "/12.obj", "stale");
    put(dir + "/notes.txt", "kept");
    hdmc::cli::write_obj_sequence(dir, seq, true);
    CHECK(names(dir) == std::set<std::string>{"1.obj", "2.obj", "notes.txt"});
    CHECK(slurp(dir + "/1.obj").rfind("v 0 0 0\n", 0) == 0);

    SUBCASE("another .obj file refuses the run before anything is written") {
        put(dir + "/frame_001.obj", "theirs");
        put(dir + "/5.obj", "stale");
        CHECK_THROWS_AS(hdmc::cli::write_obj_sequence(dir, seq, true), Error);
        CHECK(names(dir) ==
              std::set<std::string>{"1.obj", "2.obj", "5.obj", "frame_001.obj", "notes.txt"});
    }
}
