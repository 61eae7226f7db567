// Writing outputs (OutputFiles, cli.h): temporary files under unpredictable names beside their
// final paths, made durable, then renamed into place together, or removed with the folders they
// needed when the run fails.

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"

namespace hdmc::cli {

namespace {

// ".NAME.tmp-" plus 12 of 62 characters (71 bits), cut so the whole fits NAME_MAX: nobody can
// plant anything at the name before it exists, and O_EXCL refuses whatever is there anyway.
std::string temporary_name(const std::string& name) {
    static const char kChars[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
    std::random_device rng;
    std::string t = "." + name.substr(0, 255 - 1 - 5 - 12) + ".tmp-";
    for (int i = 0; i < 12; ++i)
        t += kChars[rng() % 62];
    return t;
}

std::string without_trailing_slashes(std::string dir) {
    while (dir.size() > 1 && dir.back() == '/')
        dir.pop_back();
    return dir;
}

bool write_all(int fd, const void* data, size_t size) {
    const char* p = static_cast<const char*>(data);
    while (size) {
        ssize_t n = ::write(fd, p, std::min(size, size_t(1) << 30));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return false;
        p += n;
        size -= size_t(n);
    }
    return true;
}

} // namespace

OutputFiles::~OutputFiles() {
    if (!committed_) {
        for (size_t i = 0; i < files_.size(); ++i) {
            const File& t = files_[i];
            int fd = folder_fd(t.dir);
            if (fd < 0) continue;
            unlinkat(fd, t.temp.c_str(), 0);
            // A commit that failed half-way: the frames already in place go too, so the folder
            // never holds a mixture of this run and another.
            if (i < renamed_) unlinkat(fd, t.name.c_str(), 0);
        }
    }
    for (auto& f : folders_)
        if (f.second >= 0) close(f.second);
    if (!committed_)
        for (size_t i = created_.size(); i-- > 0;)
            rmdir(created_[i].c_str());
}

int OutputFiles::open_folder(const std::string& dir, const std::string& output, bool follow) {
    for (auto& f : folders_)
        if (f.first == dir) return f.second;
    int fd = open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC | (follow ? 0 : O_NOFOLLOW));
    if (fd < 0) {
        int e = errno;
        struct stat st;
        if (!follow && lstat(dir.c_str(), &st) == 0 && S_ISLNK(st.st_mode))
            throw Error(output + ": is a symbolic link; hdmc writes only into a real folder");
        throw Error(output + ": cannot write: " + std::strerror(e));
    }
    folders_.emplace_back(dir, fd);
    return fd;
}

int OutputFiles::folder_fd(const std::string& dir) {
    std::string d = without_trailing_slashes(dir);
    for (auto& f : folders_)
        if (f.first == d) return f.second;
    return -1;
}

void OutputFiles::make_folder(const std::string& dir_in) {
    const std::string dir = without_trailing_slashes(dir_in);
    if (dir.empty()) throw Error("the output folder name is empty");
    for (size_t i = 1; i <= dir.size(); ++i) {
        if (i < dir.size() && dir[i] != '/') continue;
        std::string prefix = dir.substr(0, i);
        if (is_directory(prefix)) continue;
        if (mkdir(prefix.c_str(), 0777) == 0) {
            created_.push_back(prefix);
            continue;
        }
        int e = errno;
        if (e == EEXIST && is_directory(prefix)) continue; // made by someone else meanwhile
        // Names the output, not the part that failed: one short line even for long paths.
        throw Error(dir + ": cannot create folder: " + std::strerror(e == EEXIST ? ENOTDIR : e));
    }
    open_folder(dir, dir, false);
}

OutputFiles::File OutputFiles::split(const std::string& path) {
    size_t slash = path.find_last_of('/');
    File t;
    t.path = path;
    t.dir = slash == std::string::npos ? "." : without_trailing_slashes(path.substr(0, slash + 1));
    t.name = slash == std::string::npos ? path : path.substr(slash + 1);
    if (t.name.empty() || t.name == "." || t.name == "..")
        throw Error(path + ": cannot write: not a file name");
    return t;
}

void OutputFiles::add(const std::string& path, const void* data, size_t size) {
    File t = split(path);
    const int dir = open_folder(t.dir, path, true);
    int fd = -1;
    for (int attempt = 0; fd < 0 && attempt < 100; ++attempt) {
        t.temp = temporary_name(t.name);
        fd =
            openat(dir, t.temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
        if (fd < 0 && errno != EEXIST) break;
    }
    if (fd < 0) throw Error(path + ": cannot write: " + std::strerror(errno));
    files_.push_back(t);
    int e = 0;
    if (!write_all(fd, data, size)) e = errno ? errno : EIO;
    if (close(fd) != 0 && !e) e = errno;
    if (e) throw Error(path + ": cannot write: " + std::strerror(e));
}

void OutputFiles::remove_on_commit(const std::string& path) {
    stale_.push_back(split(path));
}

void OutputFiles::commit() {
    // Durable before any rename, so a name never points at data a crash could still lose. One
    // syncfs for a set of many files costs a fraction of an fsync each (200 OBJ frames on ext4:
    // 0.2 s against 0.8 s), but also waits for others' writes, so a few files are fsynced.
    if (files_.size() <= 8) {
        for (const File& t : files_) {
            int fd = openat(folder_fd(t.dir), t.temp.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
            int e = fd < 0 ? errno : fsync(fd) != 0 ? errno : 0;
            if (fd >= 0) close(fd);
            if (e) throw Error(t.path + ": cannot write: " + std::strerror(e));
        }
    } else {
        std::vector<std::string> synced;
        for (const File& t : files_) {
            if (std::find(synced.begin(), synced.end(), t.dir) != synced.end()) continue;
            if (syncfs(folder_fd(t.dir)) != 0)
                throw Error(t.path + ": cannot write: " + std::strerror(errno));
            synced.push_back(t.dir);
        }
    }
    for (; renamed_ < files_.size(); ++renamed_) {
        const File& t = files_[renamed_];
        int fd = folder_fd(t.dir);
        if (renameat(fd, t.temp.c_str(), fd, t.name.c_str()) != 0)
            throw Error(t.path + ": cannot write: " + std::strerror(errno));
    }
    for (const File& t : stale_) {
        int fd = open_folder(t.dir, t.path, true);
        if (unlinkat(fd, t.name.c_str(), 0) != 0 && errno != ENOENT)
            throw Error(t.path + ": cannot remove this stale frame: " + std::strerror(errno));
    }
    committed_ = true;
}

void write_file_atomic(const std::string& path, const void* data, size_t size) {
    OutputFiles out;
    out.add(path, data, size);
    out.commit();
}

} // namespace hdmc::cli
