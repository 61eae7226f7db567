// Scratch files for fuzz targets whose entry points take a path, not bytes.
// Each fuzzing process gets its own directory under /dev/shm (named by its pid) so parallel jobs
// never read each other's inputs, and a relative buffer URI in a hostile .gltf resolves inside
// that directory, not next to some unrelated file.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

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
        for (const char* n : {"nb-ext.bin", "nb-sub/ext.bin", "nb-fifo.bin", "nb-secret.bin"})
            unlink((dir_ + "/" + n).c_str());
        rmdir((dir_ + "/nb-sub").c_str());
        rmdir(dir_.c_str());
    }
    const std::string& path() const { return dir_; }

    // Writes size bytes to dir/name and returns the full path.
    std::string write(const std::string& name, const void* data, size_t size) const {
        std::string p = dir_ + "/" + name;
        write_to(p, data, size);
        return p;
    }

    // Removes every file of the directory (inputs of the previous run) but the neighbours.
    void clear() const {
        DIR* d = opendir(dir_.c_str());
        if (!d) return;
        while (dirent* e = readdir(d)) {
            std::string n = e->d_name;
            if (n != "." && n != ".." && n.compare(0, 3, "nb-") != 0)
                unlink((dir_ + "/" + n).c_str());
        }
        closedir(d);
    }

    // What a buffer or image URI of a fuzzed input can name beside it (seeds/uris.py names
    // them): nb-ext.bin, a regular file of 4096 bytes; nb-sub/ext.bin, the same in a
    // subfolder; nb-fifo.bin, a FIFO (opening it must not block); nb-secret.bin, a symlink to
    // kSecretPath outside the folder, as is kSecretPath itself by absolute path or "..". No
    // output may hold kSecret.
    static constexpr const char* kSecretPath = "/dev/shm/hdmc-fuzz-secret";
    static constexpr const char* kSecret = "HDMC-FUZZ-SECRET: a file outside the input's folder";
    void plant_neighbours() const {
        std::string secret(kSecret);
        secret.resize(4096, '#');
        write_to(kSecretPath, secret.data(), secret.size());
        std::vector<uint8_t> ext(4096);
        for (size_t i = 0; i < ext.size(); ++i)
            ext[i] = uint8_t(i * 7);
        write("nb-ext.bin", ext.data(), ext.size());
        mkdir((dir_ + "/nb-sub").c_str(), 0700);
        write("nb-sub/ext.bin", ext.data(), ext.size());
        unlink((dir_ + "/nb-fifo.bin").c_str());
        mkfifo((dir_ + "/nb-fifo.bin").c_str(), 0600);
        unlink((dir_ + "/nb-secret.bin").c_str());
        if (symlink(kSecretPath, (dir_ + "/nb-secret.bin").c_str()) != 0) std::perror(kSecretPath);
    }
    // Whether output holds kSecret: as bytes (a .glb), or base64 in a data: URI (a .gltf), at
    // any of the three alignments a byte string can have in base64.
    static bool leaks(const std::vector<uint8_t>& output) {
        auto holds = [&](const std::string& k) {
            return std::search(output.begin(), output.end(), k.begin(), k.end()) != output.end();
        };
        std::string secret(kSecret);
        if (holds(secret)) return true;
        for (size_t shift = 0; shift < 3; ++shift) {
            std::string b64 = base64(std::string(shift, '\0') + secret);
            // Drop the groups that mix in the shift's bytes or the end.
            if (holds(b64.substr(4, b64.size() - 8))) return true;
        }
        return false;
    }
    static std::string base64(const std::string& in) {
        static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        std::string out;
        for (size_t i = 0; i + 2 < in.size(); i += 3) {
            uint32_t v = uint32_t(uint8_t(in[i])) << 16 | uint32_t(uint8_t(in[i + 1])) << 8 |
                         uint8_t(in[i + 2]);
            for (int k = 3; k >= 0; --k)
                out += t[(v >> (6 * k)) & 63];
        }
        return out;
    }

  private:
    static void write_to(const std::string& p, const void* data, size_t size) {
        FILE* f = std::fopen(p.c_str(), "wb");
        if (!f || (size && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
            std::perror(p.c_str());
            std::abort();
        }
    }
    static bool is_dir(const std::string& p) {
        struct stat st;
        return stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
    }
    std::string dir_;
};

} // namespace fuzz
