// Scratch files for fuzz targets whose entry points take a path, not bytes.
// Each fuzzing process gets its own directory under /dev/shm (named by its pid) so parallel jobs
// never read each other's inputs, and a relative buffer URI in a hostile .gltf resolves inside
// that directory, not next to some unrelated file.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

namespace fuzz {

class ScratchDir {
  public:
    explicit ScratchDir(const char* tag)
        : dir_("/dev/shm/hdmc-fuzz-" + std::string(tag) + "-" + std::to_string(getpid())) {
        if (mkdir(dir_.c_str(), 0700) != 0 && !is_dir(dir_)) {
            std::perror(dir_.c_str());
            std::abort(); // not an input problem: the harness cannot run at all
        }
        clear();
    }
    ~ScratchDir() {
        clear();
        rmdir(dir_.c_str());
    }
    const std::string& path() const { return dir_; }

    // Writes size bytes to dir/name and returns the full path.
    std::string write(const std::string& name, const uint8_t* data, size_t size) const {
        std::string p = dir_ + "/" + name;
        FILE* f = std::fopen(p.c_str(), "wb");
        if (!f || (size && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
            std::perror(p.c_str());
            std::abort();
        }
        return p;
    }

    // Removes every file of the directory (inputs of the previous run).
    void clear() const {
        DIR* d = opendir(dir_.c_str());
        if (!d) return;
        while (dirent* e = readdir(d)) {
            std::string n = e->d_name;
            if (n != "." && n != "..") unlink((dir_ + "/" + n).c_str());
        }
        closedir(d);
    }

  private:
    static bool is_dir(const std::string& p) {
        struct stat st;
        return stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
    }
    std::string dir_;
};

} // namespace fuzz
