// The external files of a glTF document (buffer and image URIs), read before tinygltf parses it
// and handed to tinygltf through its file-system callbacks, which serve nothing else: so whatever
// a crafted document names, tinygltf opens no file, and every file read is one the rules below
// allowed, read once, within the memory budget.
//
// The rule: a URI that is not a data: URI names a file inside the input file's folder. After
// percent-decoding (as tinygltf decodes), it must be relative, must not have a ".." component,
// and the file opened must lie inside the folder once symlinks are resolved; it must be a regular
// file (FIFOs and devices are refused without blocking) no larger than what is left of the
// budget. A refusal names the URI, never the size or type of a file outside the folder.
// Limits::allow_outside_folder lifts the folder rule (not the others); an absolute path is then
// still joined to the folder, as tinygltf joins it.

#include <cstring>

#include <tiny_gltf.h>

#include "files.h"
#include "gltf_doc.h"

namespace hdmc::gltf::detail {

namespace {

// tinygltf's percent-decoding (which also turns '+' into a space): the file it would ask for.
int hex_value(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return 0;
}
std::string url_decode(const std::string& s) {
    std::string out;
    for (size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '+') {
            out += ' ';
        } else if (s[i] == '%' && s.size() > i + 2) {
            out += char(hex_value(s[i + 1]) << 4 | hex_value(s[i + 2]));
            i += 2;
        } else {
            out += s[i];
        }
    }
    return out;
}

// tinygltf's JoinPath: the path its callbacks receive for a file of the base folder.
std::string join_path(const std::string& folder, const std::string& name) {
    if (folder.empty()) return name;
    return folder.back() == '/' ? folder + name : folder + "/" + name;
}

bool has_dot_dot(const std::string& path) {
    size_t start = 0;
    for (;;) {
        size_t end = path.find('/', start);
        if (path.compare(start, end == std::string::npos ? std::string::npos : end - start, "..") ==
            0)
            return true;
        if (end == std::string::npos) return false;
        start = end + 1;
    }
}

bool file_exists(const std::string& path, void* user) {
    const auto& files = static_cast<const Resources*>(user)->files;
    auto it = files.find(path);
    return it != files.end() && it->second.uses > 0;
}
std::string expand_file_path(const std::string& path, void*) {
    return path;
}
bool read_whole_file(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                     void* user) {
    auto& files = static_cast<Resources*>(user)->files;
    auto it = files.find(path);
    if (it == files.end() || it->second.uses == 0) {
        if (err) *err = "not read";
        return false;
    }
    // tinygltf keeps a copy per use (the budget counted each); the last use takes the bytes.
    if (--it->second.uses == 0)
        out->swap(it->second.bytes);
    else
        out->assign(it->second.bytes.begin(), it->second.bytes.end());
    return true;
}
bool write_whole_file(std::string* err, const std::string&, const std::vector<unsigned char>&,
                      void*) {
    if (err) *err = "hdmc writes its outputs itself";
    return false;
}

} // namespace

void read_resources(const Doc& d, const nlohmann::json& j, const std::string& base_dir,
                    Resources& out, size_t& spent) {
    const std::string folder = files::real_folder(base_dir);
    if (folder.empty()) d.fail("cannot resolve the file's folder");
    size_t budget = d.limits.max_memory;
    auto visit = [&](const char* kind) {
        if (!j.contains(kind) || !j[kind].is_array()) return;
        for (size_t i = 0; i < j[kind].size(); ++i) {
            const nlohmann::json& o = j[kind][i];
            if (!o.is_object() || !o.contains("uri") || !o["uri"].is_string()) continue;
            const std::string uri = o["uri"].get<std::string>();
            if (tinygltf::IsDataURI(uri)) continue;
            std::string w =
                std::string(kind) + "[" + std::to_string(i) + "].uri " + files::quoted(uri);
            if (uri.compare(0, 5, "data:") == 0)
                d.fail(w + ": a data: URI of a type glTF does not read (not base64, or an "
                           "unknown media type)");
            std::string name = url_decode(uri);
            if (name.empty() || name.find('\0') != std::string::npos)
                d.fail(w + ": not a file name");
            if (uri.find("://") != std::string::npos)
                d.fail(w + ": a URL (hdmc reads only files beside the glTF file)");
            bool escapes = name[0] == '/' || has_dot_dot(name);
            if (escapes && !d.limits.allow_outside_folder)
                d.fail(w + ": outside the glTF file's folder (hdmc reads only files inside it)");
            std::string path = join_path(base_dir, name);
            auto known = out.files.find(path);
            if (known != out.files.end()) {
                spent += known->second.bytes.size();
                if (budget && spent > budget)
                    d.fail(w + ": named again, over the memory budget (" + std::to_string(budget) +
                           " bytes)");
                ++known->second.uses;
                continue;
            }
            std::vector<uint8_t> bytes;
            size_t left = budget ? (spent < budget ? budget - spent : 1) : 0;
            files::ReadResult r =
                files::read_regular(path, left, bytes, d.limits.allow_outside_folder ? "" : folder);
            if (r.refusal == files::Refusal::outside_folder)
                d.fail(w + ": outside the glTF file's folder (hdmc reads only files inside it)");
            if (r.refusal == files::Refusal::too_large)
                d.fail(w + ": the file has " + std::to_string(r.size) +
                       " bytes, over what is left of the memory budget (" + std::to_string(budget) +
                       " bytes in all)");
            if (r.refusal != files::Refusal::none) d.fail(w + ": " + files::reason(r));
            if (std::strcmp(kind, "buffers") == 0 && o.contains("byteLength") &&
                o["byteLength"].is_number_unsigned() &&
                o["byteLength"].get<uint64_t>() != bytes.size())
                d.fail(w + ": the file has " + std::to_string(bytes.size()) +
                       " bytes, its byteLength says " +
                       std::to_string(o["byteLength"].get<uint64_t>()));
            spent += bytes.size();
            out.files[path] = {std::move(bytes), 1};
        }
    };
    visit("buffers");
    visit("images");
    // What tinygltf makes of the rest: a data: buffer decoded to its byteLength, and a copy of
    // each image's bufferView (images are kept as bytes); validate_document has checked both.
    auto claim = [&](double bytes, const std::string& w) {
        spent += size_t(bytes);
        if (budget && spent > budget)
            d.fail(w + ": " + std::to_string(uint64_t(bytes)) +
                   " bytes, over what is left of the memory budget (" + std::to_string(budget) +
                   " bytes in all)");
    };
    if (j.contains("buffers") && j["buffers"].is_array())
        for (size_t i = 0; i < j["buffers"].size(); ++i) {
            const nlohmann::json& b = j["buffers"][i];
            if (b.contains("uri") && b["uri"].is_string() &&
                tinygltf::IsDataURI(b["uri"].get<std::string>()) && b.contains("byteLength") &&
                b["byteLength"].is_number_unsigned())
                claim(b["byteLength"].get<double>(), "buffers[" + std::to_string(i) + "]");
        }
    if (j.contains("images") && j["images"].is_array() && j.contains("bufferViews") &&
        j["bufferViews"].is_array())
        for (size_t i = 0; i < j["images"].size(); ++i) {
            const nlohmann::json& im = j["images"][i];
            if (!im.contains("bufferView") || !im["bufferView"].is_number_unsigned()) continue;
            size_t v = im["bufferView"].get<size_t>();
            if (v >= j["bufferViews"].size()) continue;
            const nlohmann::json& bv = j["bufferViews"][v];
            if (bv.contains("byteLength") && bv["byteLength"].is_number_unsigned())
                claim(bv["byteLength"].get<double>(), "images[" + std::to_string(i) +
                                                          "] (a copy of bufferViews[" +
                                                          std::to_string(v) + "])");
        }
}

tinygltf::FsCallbacks resource_callbacks(Resources& r) {
    tinygltf::FsCallbacks fs;
    fs.FileExists = file_exists;
    fs.ExpandFilePath = expand_file_path;
    fs.ReadWholeFile = read_whole_file;
    fs.WriteWholeFile = write_whole_file;
    fs.user_data = &r;
    return fs;
}

} // namespace hdmc::gltf::detail
