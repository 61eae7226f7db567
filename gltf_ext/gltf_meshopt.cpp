// EXT_meshopt_compression, read and written with libmeshoptimizer: every compressed bufferView
// of an input is decoded when the file is loaded, so the rest of this layer sees plain data;
// the output codes what gltf_scene.cpp gives it.

#include <algorithm>
#include <cassert>
#include <cstring>

#include <meshoptimizer.h>

#include "files.h"
#include "gltf_doc.h"
#include "gltf_validate.h"

namespace hdmc::gltf::detail {

namespace {

constexpr const char* kMeshoptExtension = "EXT_meshopt_compression";

// A non-negative integer member of an extension object (fallback when absent).
size_t member(const Doc& d, const nlohmann::json& o, const char* key, const std::string& w,
              int64_t fallback = -1) {
    if (!o.contains(key)) {
        if (fallback < 0) d.fail(w + "." + key + " missing");
        return size_t(fallback);
    }
    const nlohmann::json& v = o[key];
    if (!v.is_number_integer() || v.get<int64_t>() < 0)
        d.fail(w + "." + key + ": not a non-negative integer");
    return size_t(v.get<int64_t>());
}

} // namespace

void hide_meshopt_fallbacks(nlohmann::json& j) {
    if (!j.contains("buffers") || !j["buffers"].is_array()) return;
    for (nlohmann::json& b : j["buffers"])
        if (is_meshopt_fallback_buffer(b) && !b.contains("uri")) {
            // Three zero bytes (tinygltf refuses an empty buffer); no view may read them.
            b["uri"] = "data:application/octet-stream;base64,AAAA";
            b["byteLength"] = 3;
        }
}

void decode_meshopt_views(Doc& d, const nlohmann::json& j) {
    if (!j.contains("bufferViews") || !j["bufferViews"].is_array()) return;
    tinygltf::Model& m = d.model;
    // Views nothing uses never reach the output: they are not decoded.
    std::vector<bool> used;
    mark_views(d, used);
    bool any = false;
    for (size_t v = 0; v < j["bufferViews"].size() && v < m.bufferViews.size(); ++v) {
        const nlohmann::json& bj = j["bufferViews"][v];
        if (!bj.contains("extensions") || !bj["extensions"].is_object() ||
            !bj["extensions"].contains(kMeshoptExtension))
            continue;
        std::string w = "bufferViews[" + std::to_string(v) + "].extensions." + kMeshoptExtension;
        const nlohmann::json& e = bj["extensions"][kMeshoptExtension];
        if (!e.is_object()) d.fail(w + ": not an object");
        size_t buffer = member(d, e, "buffer", w), offset = member(d, e, "byteOffset", w, 0),
               length = member(d, e, "byteLength", w), stride = member(d, e, "byteStride", w),
               count = member(d, e, "count", w);
        std::string mode = e.contains("mode") && e["mode"].is_string() ? e["mode"] : "";
        std::string filter = !e.contains("filter")     ? "NONE"
                             : e["filter"].is_string() ? e["filter"].get<std::string>()
                                                       : "?";
        // libmeshoptimizer asserts on these instead of returning an error, so they are ours.
        if (mode == "ATTRIBUTES") {
            if (stride % 4 || stride == 0 || stride > 256)
                d.fail(w + ": byteStride " + std::to_string(stride) +
                       " (ATTRIBUTES needs a multiple of 4 up to 256)");
        } else if (mode == "TRIANGLES" || mode == "INDICES") {
            if (stride != 2 && stride != 4)
                d.fail(w + ": byteStride " + std::to_string(stride) + " (" + mode +
                       " needs 2 or 4)");
            if (mode == "TRIANGLES" && count % 3)
                d.fail(w + ": count " + std::to_string(count) + " is not a multiple of 3");
        } else {
            d.fail(w + ": mode must be ATTRIBUTES, TRIANGLES or INDICES");
        }
        if (filter != "NONE" && mode != "ATTRIBUTES")
            d.fail(w + ": filter " + files::quoted(filter) + " on " + mode + " data");
        if ((filter == "OCTAHEDRAL" && stride != 4 && stride != 8) ||
            (filter == "QUATERNION" && stride != 8))
            d.fail(w + ": filter " + files::quoted(filter) + " with byteStride " +
                   std::to_string(stride));
        if (filter != "NONE" && filter != "OCTAHEDRAL" && filter != "QUATERNION" &&
            filter != "EXPONENTIAL")
            d.fail(w + ": unknown filter " + files::quoted(filter));
        if (buffer >= m.buffers.size())
            d.fail(w + ".buffer: " + std::to_string(buffer) + " out of range");
        const std::vector<unsigned char>& src = m.buffers[buffer].data;
        if (offset > src.size() || length > src.size() - offset)
            d.fail(w + ": bytes " + std::to_string(offset) + ".." +
                   std::to_string(offset + length) + " are past the end of buffers[" +
                   std::to_string(buffer) + "] (" + std::to_string(src.size()) + " bytes)");
        if (count > SIZE_MAX / stride) d.fail(w + ": count x byteStride overflows");
        check_budget(d, double(count) * double(stride),
                     w + ": decoding " + std::to_string(count) + " elements of " +
                         std::to_string(stride) + " bytes");
        if (count * stride != m.bufferViews[v].byteLength)
            d.fail(w + ": count x byteStride = " + std::to_string(count * stride) +
                   ", the bufferView's byteLength is " +
                   std::to_string(m.bufferViews[v].byteLength));
        int view_stride = m.bufferViews[v].byteStride;
        if (view_stride && size_t(view_stride) != stride)
            d.fail(w + ": byteStride " + std::to_string(stride) + ", the bufferView's is " +
                   std::to_string(view_stride));
        if (!used[v]) continue;
        std::vector<uint8_t> out(count * stride);
        const unsigned char* in = src.data() + offset;
        int res = mode == "ATTRIBUTES"
                      ? meshopt_decodeVertexBuffer(out.data(), count, stride, in, length)
                  : mode == "TRIANGLES"
                      ? meshopt_decodeIndexBuffer(out.data(), count, stride, in, length)
                      : meshopt_decodeIndexSequence(out.data(), count, stride, in, length);
        if (res != 0)
            d.fail(w + ": the " + mode + " data does not decode (libmeshoptimizer error " +
                   std::to_string(res) + ")");
        if (filter == "OCTAHEDRAL") meshopt_decodeFilterOct(out.data(), count, stride);
        if (filter == "QUATERNION") meshopt_decodeFilterQuat(out.data(), count, stride);
        if (filter == "EXPONENTIAL") meshopt_decodeFilterExp(out.data(), count, stride);
        tinygltf::BufferView& bv = m.bufferViews[v];
        bv.extensions.erase(kMeshoptExtension);
        bv.buffer = -1;
        bv.byteOffset = 0;
        d.pending[int(v)] = std::move(out);
        MeshoptView kept{{}, count, stride, filter, mode, {}};
        check_budget(d, double(length), w);
        kept.coded.assign(in, in + length);
        d.meshopt[int(v)] = std::move(kept);
        any = true;
    }
    if (any) {
        remove_all(m.extensionsUsed, kMeshoptExtension);
        remove_all(m.extensionsRequired, kMeshoptExtension);
    }
}

int add_meshopt_view(Doc& d, std::vector<uint8_t> input, std::vector<uint8_t> decoded, size_t count,
                     size_t stride, const char* filter, const char* mode, int target, bool vertex) {
    assert(decoded.size() == count * stride && (input.empty() || input.size() == decoded.size()));
    int view = add_pending_view(d, std::move(decoded), target);
    if (vertex) d.model.bufferViews[size_t(view)].byteStride = int(stride);
    d.meshopt[view] = MeshoptView{std::move(input), count, stride, filter, mode, {}};
    return view;
}

size_t append_meshopt_view(const MeshoptView& mv, const uint8_t* pending,
                           std::vector<uint8_t>& data) {
    assert(mv.coded.empty() || mv.input.empty());
    if (!mv.coded.empty()) {
        data.insert(data.end(), mv.coded.begin(), mv.coded.end());
        return mv.coded.size();
    }
    const uint8_t* input = mv.input.empty() ? pending : mv.input.data();
    size_t at = data.size(), coded = 0;
    if (mv.mode == "ATTRIBUTES") {
        data.resize(at + meshopt_encodeVertexBufferBound(mv.count, mv.stride));
        coded = meshopt_encodeVertexBuffer(&data[at], data.size() - at, input, mv.count, mv.stride);
    } else { // indices of 2 or 4 bytes, as decode_meshopt_views checked
        std::vector<unsigned> indices(mv.count);
        for (size_t i = 0; i < mv.count; ++i) {
            uint32_t x = 0;
            std::memcpy(&x, input + i * mv.stride, mv.stride); // little-endian low bytes
            indices[i] = x;
        }
        unsigned top = indices.empty() ? 0 : *std::max_element(indices.begin(), indices.end());
        data.resize(at + (mv.mode == "TRIANGLES"
                              ? meshopt_encodeIndexBufferBound(mv.count, size_t(top) + 1)
                              : meshopt_encodeIndexSequenceBound(mv.count, size_t(top) + 1)));
        coded = mv.mode == "TRIANGLES" ? meshopt_encodeIndexBuffer(&data[at], data.size() - at,
                                                                   indices.data(), mv.count)
                                       : meshopt_encodeIndexSequence(&data[at], data.size() - at,
                                                                     indices.data(), mv.count);
    }
    data.resize(at + coded);
    return coded;
}

void describe_meshopt_views(nlohmann::json& j, const std::vector<MeshoptWritten>& written) {
    if (written.empty()) return;
    size_t fallback_length = 0, fallback = j["buffers"].size();
    for (const MeshoptWritten& w : written) {
        nlohmann::json& bv = j["bufferViews"][size_t(w.view)];
        nlohmann::json ext = {{"buffer", 0},
                              {"byteOffset", bv.value("byteOffset", 0)},
                              {"byteLength", w.coded_length},
                              {"byteStride", w.stride},
                              {"count", w.count},
                              {"mode", w.mode}};
        if (w.filter != "NONE") ext["filter"] = w.filter;
        // The view itself names where a decoder puts the data: in the fallback buffer, which
        // has no bytes of its own.
        bv["buffer"] = fallback;
        fallback_length = (fallback_length + 3) / 4 * 4; // 2-byte indices leave odd lengths
        bv["byteOffset"] = fallback_length;
        bv["byteLength"] = w.count * w.stride;
        bv["extensions"][kMeshoptExtension] = ext;
        fallback_length += w.count * w.stride;
    }
    j["buffers"].push_back({{"byteLength", fallback_length},
                            {"extensions", {{kMeshoptExtension, {{"fallback", true}}}}}});
    for (const char* list : {"extensionsUsed", "extensionsRequired"}) {
        nlohmann::json& l = j[list];
        if (std::find(l.begin(), l.end(), kMeshoptExtension) == l.end())
            l.push_back(kMeshoptExtension);
    }
}

} // namespace hdmc::gltf::detail
