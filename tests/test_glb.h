// GLB files in the glTF tests: written, read and taken apart.
#pragma once

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

inline void write_bytes(const std::string& path, const std::vector<uint8_t>& b) {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

inline std::vector<uint8_t> read_bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
}

// Appends v to a binary chunk at a 4-byte boundary; returns where it starts.
template <typename T> size_t append(std::vector<uint8_t>& bin, const std::vector<T>& v) {
    while (bin.size() % 4)
        bin.push_back(0);
    size_t at = bin.size();
    bin.resize(at + v.size() * sizeof(T));
    std::memcpy(&bin[at], v.data(), v.size() * sizeof(T));
    return at;
}

// The GLB's JSON and binary chunks.
inline nlohmann::json glb_json(const std::vector<uint8_t>& b, std::vector<uint8_t>* bin = nullptr) {
    uint32_t n = 0;
    std::memcpy(&n, &b[12], 4);
    if (bin) bin->assign(b.begin() + 28 + n, b.end());
    return nlohmann::json::parse(std::string(b.begin() + 20, b.begin() + 20 + n));
}

inline std::vector<uint8_t> make_glb(const nlohmann::json& j, std::vector<uint8_t> bin) {
    std::string text = j.dump();
    while (text.size() % 4)
        text += ' ';
    while (bin.size() % 4)
        bin.push_back(0);
    std::vector<uint8_t> out(12);
    auto put = [&](uint32_t x) {
        for (int i = 0; i < 4; ++i)
            out.push_back(uint8_t(x >> (8 * i)));
    };
    put(uint32_t(text.size()));
    put(0x4E4F534A);
    out.insert(out.end(), text.begin(), text.end());
    put(uint32_t(bin.size()));
    put(0x004E4942);
    out.insert(out.end(), bin.begin(), bin.end());
    uint32_t header[3] = {0x46546C67, 2, uint32_t(out.size())};
    std::memcpy(out.data(), header, 12);
    return out;
}
