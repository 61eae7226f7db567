// hdmc-view: the readout panel: figures of the stream and of the frame on screen, and the
// per-frame plots (see ui_widgets.h).

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "app.h"
#include "ui_widgets.h"

namespace hdmc::view {

namespace {

void section_readout(AppState& state) {
    const Sequence* s = state.sequence.get();
    const EncodedStream* st = state.stream.get();
    if (!s || !st) {
        ImGui::TextDisabled("waiting for the first stream");
        return;
    }
    const bool live = state.shown_valid && is_current(state, state.shown);
    if (st->stored)
        ImGui::TextColored(ImVec4(0.55f, 0.85f, 0.6f, 1), "stream stored in the file");
    else
        ImGui::TextDisabled("stream %s", stream_origin(*s, *st));
    if (!st->measured) {
        // The stream's own figures stay; there is no original to measure the error against.
        ImGui::TextColored(ImVec4(1, 0.75f, 0.45f, 1), "RMS: unavailable (no original)");
        record(state, "readout_rms");
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip("Open with --original DIR (or the Open box's second field): the\n"
                              "OBJ frames the stream was made from.");
    } else if (!s->has_original) {
        ImGui::TextDisabled("errors vs the file's decoding (no original)");
    }
    if (!ImGui::BeginTable("readout", 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingStretchProp))
        return;
    const DecodedFrame& f = state.shown;
    if (live) {
        row("frame", "%u (%s), %u bytes", f.frame,
            kFrameTypeNames[std::min<unsigned>(f.info.type, 4)], f.info.payload_bytes);
        if (st->measured) row("frame RMS / max", "%.4g / %.4g", f.rms, f.max_error);
        if (st->normal_measured && !f.normal_error.empty())
            row("frame normal angle", "%.3g mean, %.3g max deg", f.normal_mean_degrees,
                f.normal_max_degrees);
        if (state.loss.active()) {
            ImGui::TableNextRow();
            ImGui::TableSetColumnIndex(0);
            ImGui::TextUnformatted("frame status");
            ImGui::TableSetColumnIndex(1);
            unsigned k = std::min<unsigned>(f.status, 2);
            ImGui::PushStyleColor(ImGuiCol_Text, kStatusColours[k]);
            ImGui::TextUnformatted(kStatusNames[k]);
            ImGui::PopStyleColor();
        }
    } else {
        row("frame", "%u (decoding)", state.frame);
    }
    // Playback cost: frames the decoder reached from the frame before, over the last second;
    // a seek decodes a reference chain and is shown apart.
    const auto& pd = state.playback_decodes;
    if (!pd.empty()) {
        double sum = 0, worst = 0;
        for (const auto& p : pd) {
            sum += p.second;
            worst = std::max(worst, p.second);
        }
        row("decode / frame", "%.2f ms mean, %.2f worst", sum / double(pd.size()), worst);
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip("hdmc_decoder_decode_frame of the %zu frames shown in the last\n"
                              "second that followed the frame decoded before them",
                              pd.size());
    } else {
        row("decode / frame", "(not playing)");
    }
    if (state.seek_ms >= 0) row("seek", "%.2f ms (to frame %u)", state.seek_ms, state.seek_frame);
    row("app", "%zu frames/s", state.drawn_times.size());
    const LossAnalysis* loss = current_loss(state);
    if (st->measured) {
        if (loss)
            row("sequence RMS", "%.4g (no loss %.4g)%s", loss->rms, st->metrics.rms,
                loss->complete ? "" : " ...");
        else
            row("sequence RMS", "%.4g", st->metrics.rms);
        record(state, "readout_rms");
        row("KG error", "%.4g %%", st->metrics.kg);
        row("PSNR", "%.2f dB", st->metrics.psnr);
    }
    row("stream size", "%s (%zu B)", human_bytes(double(st->bytes.size())).c_str(),
        st->bytes.size());
    row("bits/vertex/frame", "%.3f",
        hdmc_bits_per_vertex_frame(st->bytes.size(), s->vertex_count, s->frame_count));
    row("ratio", "%.1f : 1", double(s->raw_bytes) / double(std::max<size_t>(st->bytes.size(), 1)));
    row("stream", "%s, %s, step %.3e", hdmc_structure_name(st->info.structure),
        st->info.mode == HDMC_MODE_BEST ? "best" : "paper", st->info.step);
    if (!st->normal_bytes.empty()) {
        row("NORMAL stream", "%s, step %.3g", human_bytes(double(st->normal_bytes.size())).c_str(),
            st->normal_info.step);
        if (st->normal_measured)
            row("normal angle", "%.3g mean, %.3g max deg%s", st->normal_mean_degrees,
                st->normal_max_degrees, s->normals_original ? "" : " (vs the file's)");
        else
            row("normal angle", "unavailable (no original)");
        record(state, "readout_normals");
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip("Angle of the decoded normals (base + delta, as a player shows\n"
                              "them) against the %s, over every frame and vertex: what\n"
                              "hdmc eval reports. An original: --original FILE.glb.",
                              s->normals_original ? "original's" : "file's decoding");
    }
    ImGui::EndTable();
}

void status_legend() {
    for (int k = 0; k < 3; ++k) {
        if (k) ImGui::SameLine();
        ImGui::PushStyleColor(ImGuiCol_Text, kStatusColours[k]);
        ImGui::TextUnformatted(k == 0 ? "exact" : k == 1 ? "| concealed" : "| drifted");
        ImGui::PopStyleColor();
    }
    ImGui::SameLine();
    ImGui::TextDisabled("| tick: I/LTR");
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip(
            "Strip: the status of every frame of the damaged decode; white ticks mark\n"
            "the I and LTR frames. Grey line: RMS per frame without the loss.");
}

void section_plots(AppState& state) {
    const EncodedStream* st = state.stream.get();
    if (!st) return;
    ImGui::SetNextItemWidth(-1);
    char overlay[64];
    std::snprintf(overlay, sizeof overlay, "bits per frame (max %.0f)",
                  *std::max_element(st->frame_bits.begin(), st->frame_bits.end()));
    frame_plot(state, "##bits", "plot_bits", st->frame_bits, overlay);
    const LossAnalysis* loss = current_loss(state);
    const bool original = st->measured;
    if (loss && original) {
        // The damaged decode, with the undamaged one in grey under it and the status strip.
        std::snprintf(overlay, sizeof overlay, "RMS per frame, loss vs none (max %.3g)",
                      *std::max_element(loss->frame_rms.begin(), loss->frame_rms.end()));
        ImGui::SetNextItemWidth(-1);
        frame_plot(state, "##rms", "plot_rms", loss->frame_rms, overlay, &st->frame_rms,
                   &loss->status, &st->frames);
        status_legend();
    } else if (loss) {
        ImGui::SetNextItemWidth(-1);
        frame_plot(state, "##rms", "plot_rms", st->frame_bits, "frame status (no original: no RMS)",
                   nullptr, &loss->status, &st->frames);
        status_legend();
    } else if (original) {
        std::snprintf(overlay, sizeof overlay, "RMS per frame (max %.3g)",
                      *std::max_element(st->frame_rms.begin(), st->frame_rms.end()));
        ImGui::SetNextItemWidth(-1);
        frame_plot(state, "##rms", "plot_rms", st->frame_rms, overlay);
    }
    if (st->normal_measured && !st->frame_max_degrees.empty()) {
        std::snprintf(
            overlay, sizeof overlay, "largest normal angle per frame (max %.3g deg)",
            double(*std::max_element(st->frame_max_degrees.begin(), st->frame_max_degrees.end())));
        ImGui::SetNextItemWidth(-1);
        frame_plot(state, "##normals", "plot_normals", st->frame_max_degrees, overlay);
    }
}

} // namespace

void readout_contents(AppState& state) {
    section_readout(state); // the window's title says "Readout"
    if (ImGui::CollapsingHeader("Plots", ImGuiTreeNodeFlags_DefaultOpen)) section_plots(state);
}

} // namespace hdmc::view
