// `hdmc bd`: Bjontegaard deltas between any rate-quality curves given as CSV, so that scripts
// comparing hdmc with other codecs (tools/peers/run.sh) use the library's BD implementation
// (hdmc_bd_rate / hdmc_bd_quality, piecewise cubic) instead of a second one.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "cli.h"
#include "commands.h"

namespace hdmc::cli {

namespace {

std::vector<std::string> split_line(const std::string& s, char sep) {
    std::vector<std::string> out;
    std::string item;
    std::stringstream ss(s);
    while (std::getline(ss, item, sep)) {
        while (!item.empty() && (item.back() == '\r' || item.back() == ' '))
            item.pop_back();
        while (!item.empty() && item.front() == ' ')
            item.erase(item.begin());
        out.push_back(item);
    }
    return out;
}

struct Curve {
    std::string name;
    std::vector<double> rate, quality;
};

double parse_number(const std::string& s, const std::string& where) {
    char* end = nullptr;
    double v = std::strtod(s.c_str(), &end);
    if (s.empty() || *end || !std::isfinite(v)) throw Error(where + ": not a number: '" + s + "'");
    return v;
}

} // namespace

int cmd_bd(int argc, char** argv) {
    CommandSpec spec{
        "bd",
        "POINTS.csv [--quality psnr|rms] [--anchors A,B,...] [--method pchip|cubic]",
        "Reads rate-quality points from a CSV with a header row naming at least the columns "
        "codec, bytes and the quality column (psnr by default), one row per point, and prints "
        "for every pair of codecs the Bjontegaard delta of file size at equal quality (percent; "
        "negative: the codec is smaller than the anchor) and the delta of quality at equal size. "
        "Uses the library's hdmc_bd_rate / hdmc_bd_quality. A pair whose quality ranges do not "
        "overlap is reported as null (n/a).",
        {{"quality", "COLUMN",
          "quality column: psnr (default) or rms, or any other numeric column"},
         {"anchors", "A,B,...", "anchors (default: every codec)"},
         {"method", "NAME", "pchip (default; piecewise cubic) or cubic (VCEG-M33 polynomial)"}},
        1,
        1};
    Args args;
    if (!parse_args(spec, argc, argv, args)) return 0;
    std::string qcol = args.get("quality", "psnr");
    std::string method_name = args.get("method", "pchip");
    hdmc_bd_method method;
    if (method_name == "pchip")
        method = HDMC_BD_PCHIP;
    else if (method_name == "cubic")
        method = HDMC_BD_CUBIC;
    else
        throw Error("--method: unknown method '" + method_name + "' (pchip, cubic)", 2);

    std::ifstream in(args.positional[0]);
    if (!in) throw Error("cannot open " + args.positional[0]);
    std::string line;
    if (!std::getline(in, line)) throw Error(args.positional[0] + ": empty file");
    std::vector<std::string> header = split_line(line, ',');
    int ci = -1, bi = -1, qi = -1;
    for (size_t i = 0; i < header.size(); ++i) {
        if (header[i] == "codec") ci = int(i);
        if (header[i] == "bytes") bi = int(i);
        if (header[i] == qcol) qi = int(i);
    }
    if (ci < 0 || bi < 0 || qi < 0)
        throw Error(args.positional[0] + ": the header needs the columns codec, bytes and " + qcol);
    std::vector<Curve> curves;
    for (size_t row = 2; std::getline(in, line); ++row) {
        if (line.empty() || line == "\r") continue;
        std::vector<std::string> cells = split_line(line, ',');
        std::string where = args.positional[0] + ":" + std::to_string(row);
        if (cells.size() < header.size()) throw Error(where + ": too few columns");
        Curve* c = nullptr;
        for (Curve& k : curves)
            if (k.name == cells[size_t(ci)]) c = &k;
        if (!c) curves.push_back(Curve{cells[size_t(ci)], {}, {}}), c = &curves.back();
        c->rate.push_back(parse_number(cells[size_t(bi)], where));
        c->quality.push_back(parse_number(cells[size_t(qi)], where));
    }
    if (curves.size() < 2) throw Error(args.positional[0] + ": fewer than two codecs");

    std::vector<std::string> anchors;
    if (args.has("anchors")) {
        anchors = split_line(args.get("anchors", ""), ',');
        for (const std::string& a : anchors) {
            bool found = false;
            for (const Curve& c : curves)
                found |= c.name == a;
            if (!found) throw Error("--anchors: no codec '" + a + "' in " + args.positional[0], 2);
        }
    } else {
        for (const Curve& c : curves)
            anchors.push_back(c.name);
    }

    json jbd = json::object();
    std::ostringstream md;
    md << "| codec | anchor | BD file size (%) | BD " << qcol << " |\n|---|---|---|---|\n";
    for (const std::string& a : anchors) {
        const Curve* base = nullptr;
        for (const Curve& c : curves)
            if (c.name == a) base = &c;
        for (const Curve& c : curves) {
            if (c.name == a) continue;
            double rate = NAN, q = NAN;
            hdmc_result r1 =
                hdmc_bd_rate(&rate, base->rate.data(), base->quality.data(), base->rate.size(),
                             c.rate.data(), c.quality.data(), c.rate.size(), method);
            hdmc_result r2 =
                hdmc_bd_quality(&q, base->rate.data(), base->quality.data(), base->rate.size(),
                                c.rate.data(), c.quality.data(), c.rate.size(), method);
            jbd[c.name][a] = json{{"bd_rate_percent", r1 == HDMC_OK ? json(rate) : json(nullptr)},
                                  {"bd_quality", r2 == HDMC_OK ? json(q) : json(nullptr)}};
            char buf[256], x[32] = "n/a", y[32] = "n/a";
            if (r1 == HDMC_OK) std::snprintf(x, sizeof x, "%+.2f", rate);
            if (r2 == HDMC_OK) std::snprintf(y, sizeof y, "%+.4g", q);
            std::snprintf(buf, sizeof buf, "| %s | %s | %s | %s |\n", c.name.c_str(), a.c_str(), x,
                          y);
            md << buf;
        }
    }
    if (args.json) {
        json jc = json::object();
        for (const Curve& c : curves)
            jc[c.name] = c.rate.size();
        std::printf("%s\n",
                    json{{"quality", qcol}, {"method", method_name}, {"points", jc}, {"bd", jbd}}
                        .dump(2)
                        .c_str());
    } else {
        std::printf("%s", md.str().c_str());
    }
    return 0;
}

} // namespace hdmc::cli
