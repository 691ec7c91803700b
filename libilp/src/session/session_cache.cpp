// Session::save() / load(): the session's state in a folder (`ilp solve --cache DIR`).
//   manifest.json      format, version, the host's fingerprint of the inputs, the layout, the
//                      matrix's size, the last design's solve options, the bound's working set
//   contributions.bin  the matrix: a 56-byte header (magic "ILPCMAT1", format version 1 as a
//                      little-endian u32 (so a file of the other byte order is refused), flags
//                      (1: standard errors follow), candidates and sensors as u64, a 64-bit
//                      checksum of the payload, the layout as 16 hex digits), then the floats,
//                      candidate-major as in memory (and the standard errors)
//   design.json        the last design (design_to_json)
// The folder is written as one unit (staged beside it, then put in place); a matrix unchanged
// since it was loaded (and its checksum checked) from the same folder is hard-linked into the new
// one, not written again.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/staged_folder.hpp"
#include "ilp/error.hpp"
#include "ilp/output.hpp"
#include "session/session_state.hpp"

namespace ilp {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kManifest = "manifest.json";
constexpr const char* kMatrixFile = "contributions.bin";
constexpr const char* kDesignFile = "design.json";
constexpr const char* kFormat = "ilp-session-cache";
constexpr int kVersion = 1;
constexpr char kMagic[8] = {'I', 'L', 'P', 'C', 'M', 'A', 'T', '1'};
constexpr size_t kHeaderBytes = 56;

struct MatrixHeader {
    uint32_t version = 0, flags = 0;
    uint64_t candidates = 0, sensors = 0, checksum = 0;
    std::string layout;
};

// 64-bit words, FNV-style (fast enough for a matrix of 10^8 floats; detects truncation and flips).
uint64_t payload_checksum(const ContributionMatrix& m) {
    uint64_t h = 1469598103934665603ull;
    auto mix = [&](const float* p, size_t n) {
        size_t i = 0;
        for (; i + 2 <= n; i += 2) {
            uint64_t w;
            std::memcpy(&w, p + i, 8);
            h = (h ^ w) * 1099511628211ull;
            h ^= h >> 29;
        }
        if (i < n) {
            uint32_t w;
            std::memcpy(&w, p + i, 4);
            h = (h ^ w) * 1099511628211ull;
        }
    };
    const size_t n = m.candidates() * m.column_size();
    if (n > 0) mix(m.column(0), n);
    if (m.has_std_error() && n > 0) mix(m.std_error_column(0), n);
    return h;
}

void put_u32(std::string& s, uint32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); }
void put_u64(std::string& s, uint64_t v) { s.append(reinterpret_cast<const char*>(&v), 8); }

std::string header_bytes(const ContributionMatrix& m, const std::string& layout, uint64_t checksum) {
    std::string h(kMagic, 8);
    put_u32(h, kVersion);
    put_u32(h, m.has_std_error() ? 1u : 0u);
    put_u64(h, m.candidates());
    put_u64(h, m.sensors());
    put_u64(h, checksum);
    h += layout;
    h.resize(kHeaderBytes, '0');
    return h;
}

// Reads and checks the header; throws naming the file.
MatrixHeader read_header(std::istream& in, const std::string& path) {
    char b[kHeaderBytes];
    if (!in.read(b, kHeaderBytes)) throw Error(path, 0, "truncated: shorter than the 56-byte header of a contribution matrix");
    if (std::memcmp(b, kMagic, 8) != 0) throw Error(path, 0, "not a contribution matrix of a session cache (bad magic)");
    MatrixHeader h;
    std::memcpy(&h.version, b + 8, 4);
    std::memcpy(&h.flags, b + 12, 4);
    std::memcpy(&h.candidates, b + 16, 8);
    std::memcpy(&h.sensors, b + 24, 8);
    std::memcpy(&h.checksum, b + 32, 8);
    h.layout.assign(b + 40, 16);
    if (h.version != uint32_t(kVersion))
        throw Error(path, 0, "format version " + std::to_string(h.version) + " (or another byte order); this ilp reads version " +
                                 std::to_string(kVersion));
    if (h.flags > 1) throw Error(path, 0, "unknown flags " + std::to_string(h.flags));
    return h;
}

void write_bytes(const std::string& path, const char* data, size_t n, std::ofstream& out) {
    out.write(data, std::streamsize(n));
    if (!out) throw Error(path, 0, "cannot write: " + std::string(std::strerror(errno)));
}

// True when `path` already holds this matrix (same header, the size it must have).
bool holds_matrix(const std::string& path, const std::string& header) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return false;
    std::ifstream in(path, std::ios::binary);
    std::string h(kHeaderBytes, '\0');
    if (!in.read(&h[0], std::streamsize(kHeaderBytes)) || h != header) return false;
    uint64_t c, s;
    std::memcpy(&c, h.data() + 16, 8);
    std::memcpy(&s, h.data() + 24, 8);
    uint32_t flags;
    std::memcpy(&flags, h.data() + 12, 4);
    const uintmax_t want = kHeaderBytes + uintmax_t(c) * 3 * s * sizeof(float) * (flags ? 2 : 1);
    return fs::file_size(path, ec) == want && !ec;
}

}  // namespace

void Session::save(const std::string& dir, const std::vector<std::pair<std::string, std::string>>& fingerprint,
                   const std::vector<std::string>& protected_inputs) const {
    const State& st = *s_;
    if (!st.design || st.layout.empty()) throw Error(dir, 0, "session: nothing to save before the first solve");
    json manifest;
    manifest["format"] = kFormat;
    manifest["version"] = kVersion;
    json fp = json::object();
    for (const auto& kv : fingerprint) fp[kv.first] = kv.second;
    manifest["fingerprint"] = fp;
    manifest["layout"] = st.layout;
    manifest["candidates"] = st.matrix.candidates();
    manifest["sensors"] = st.matrix.sensors();
    manifest["matrix"] = kMatrixFile;
    manifest["design"] = kDesignFile;
    manifest["design_signature"] = st.design_signature;
    manifest["bound_set"] = st.bound_set;
    manifest["reference_ratio"] = std::isfinite(st.reference_ratio) ? st.reference_ratio : -1.0;
    // The last solve's targets and weights per sensor (the next run's edit is found against them).
    json targets = json::array();
    for (const auto& t : st.targets)
        targets.push_back({std::isfinite(t.first.r) ? t.first.r : 0.0f, std::isfinite(t.first.g) ? t.first.g : 0.0f,
                           std::isfinite(t.first.b) ? t.first.b : 0.0f, std::isfinite(t.second) ? t.second : 0.0f});
    manifest["targets"] = targets;
    const std::string design_text = design_to_json(*st.design);

    core::StagedFolder folder(dir, protected_inputs);
    const uint64_t checksum = payload_checksum(st.matrix);
    const std::string header = header_bytes(st.matrix, st.layout, checksum);
    const std::string old_matrix = (fs::path(dir) / kMatrixFile).string();
    const std::string matrix_path = folder.staging_path(kMatrixFile);
    std::error_code ec;
    bool linked = false;
    if (!st.verified_file.empty() && fs::weakly_canonical(old_matrix, ec).string() == st.verified_file &&
        holds_matrix(old_matrix, header)) {
        fs::create_hard_link(old_matrix, matrix_path, ec);
        linked = !ec;
    }
    if (!linked) {
        std::ofstream out(matrix_path, std::ios::binary | std::ios::trunc);
        if (!out) throw Error(matrix_path, 0, "cannot create: " + std::string(std::strerror(errno)));
        write_bytes(matrix_path, header.data(), header.size(), out);
        const size_t n = st.matrix.candidates() * st.matrix.column_size();
        if (n > 0) {
            write_bytes(matrix_path, reinterpret_cast<const char*>(st.matrix.column(0)), n * sizeof(float), out);
            if (st.matrix.has_std_error())
                write_bytes(matrix_path, reinterpret_cast<const char*>(st.matrix.std_error_column(0)), n * sizeof(float),
                            out);
        }
        out.close();
        if (!out) throw Error(matrix_path, 0, "cannot write: " + std::string(std::strerror(errno)));
    }
    write_file_atomic(folder.staging_path(kDesignFile), design_text);
    write_file_atomic(folder.staging_path(kManifest), manifest.dump(2) + "\n");
    folder.commit("ilp session cache (manifest.json, contributions.bin, design.json)");
}

bool Session::load(const std::string& dir, const std::vector<std::pair<std::string, std::string>>& fingerprint,
                   std::string* why) {
    auto say = [&](const std::string& w) {
        if (why) *why = w;
        return false;
    };
    std::error_code ec;
    const std::string manifest_path = (fs::path(dir) / kManifest).string();
    if (!fs::exists(dir, ec)) return say("no cache in " + dir + " yet");
    if (!fs::is_directory(dir, ec)) throw Error(dir, 0, "the cache is not a folder");
    if (!fs::exists(manifest_path, ec)) {
        if (fs::is_empty(dir, ec)) return say("no cache in " + dir + " yet");
        throw Error(manifest_path, 0, "missing: " + dir + " is not a session cache (or an incomplete one)");
    }
    json m;
    {
        std::ifstream in(manifest_path);
        if (!in) throw Error(manifest_path, 0, "cannot read: " + std::string(std::strerror(errno)));
        try {
            m = json::parse(in);
        } catch (const json::exception& e) {
            throw Error(manifest_path, 0, std::string("not valid JSON: ") + e.what());
        }
    }
    std::string layout, signature;
    uint64_t candidates = 0, sensors = 0;
    std::vector<uint32_t> bound_set;
    double ratio = -1;
    std::vector<std::pair<Rgb, float>> targets;
    try {
        if (!m.is_object() || m.value("format", "") != kFormat)
            throw Error(manifest_path, 0, "not a session cache manifest (\"format\" is not \"ilp-session-cache\")");
        if (m.at("version").get<int>() != kVersion)
            throw Error(manifest_path, 0, "format version " + m.at("version").dump() + "; this ilp reads version " +
                                              std::to_string(kVersion));
        const json& fp = m.at("fingerprint");
        if (!fp.is_object()) throw Error(manifest_path, 0, "\"fingerprint\" is not an object");
        for (const auto& kv : fingerprint) {
            if (!fp.contains(kv.first)) return say(kv.first + " is not in the cache's fingerprint");
            if (!fp.at(kv.first).is_string() || fp.at(kv.first).get<std::string>() != kv.second)
                return say(kv.first + " changed (cache: " + fp.at(kv.first).dump() + ", now: \"" + kv.second + "\")");
        }
        if (fp.size() != fingerprint.size()) return say("the cache's fingerprint has other inputs");
        layout = m.at("layout").get<std::string>();
        candidates = m.at("candidates").get<uint64_t>();
        sensors = m.at("sensors").get<uint64_t>();
        signature = m.at("design_signature").get<std::string>();
        bound_set = m.at("bound_set").get<std::vector<uint32_t>>();
        ratio = m.at("reference_ratio").get<double>();
        for (const json& t : m.at("targets")) {
            const auto v = t.get<std::vector<float>>();
            if (v.size() != 4) throw Error(manifest_path, 0, "\"targets\": each entry needs r, g, b and a weight");
            targets.emplace_back(Rgb(v[0], v[1], v[2]), v[3]);
        }
    } catch (const json::exception& e) {
        throw Error(manifest_path, 0, std::string("bad field: ") + e.what());
    }
    if (layout.size() != 16) throw Error(manifest_path, 0, "\"layout\" is not 16 hex digits");

    const std::string matrix_path = (fs::path(dir) / kMatrixFile).string();
    std::ifstream in(matrix_path, std::ios::binary);
    if (!in) throw Error(matrix_path, 0, "cannot read: " + std::string(std::strerror(errno)));
    const MatrixHeader h = read_header(in, matrix_path);
    if (h.candidates != candidates || h.sensors != sensors || h.layout != layout)
        throw Error(matrix_path, 0, "does not match " + manifest_path + " (size or layout)");
    const bool with_std = h.flags & 1u;
    const uintmax_t payload = uintmax_t(candidates) * 3 * sensors * sizeof(float) * (with_std ? 2 : 1);
    const uintmax_t size = fs::file_size(matrix_path, ec);
    if (ec || size != kHeaderBytes + payload)
        throw Error(matrix_path, 0, "truncated or padded: " + std::to_string(size) + " bytes, the header says " +
                                        std::to_string(kHeaderBytes + payload));
    ContributionMatrix matrix(size_t(candidates), size_t(sensors), with_std);
    const size_t n = matrix.candidates() * matrix.column_size();
    if (n > 0) {
        in.read(reinterpret_cast<char*>(matrix.column(0)), std::streamsize(n * sizeof(float)));
        if (with_std) in.read(reinterpret_cast<char*>(matrix.std_error_column(0)), std::streamsize(n * sizeof(float)));
        if (!in) throw Error(matrix_path, 0, "truncated while reading the matrix");
    }
    if (payload_checksum(matrix) != h.checksum)
        throw Error(matrix_path, 0, "checksum mismatch: the matrix is corrupt");
    LightDesign design = read_design_json((fs::path(dir) / kDesignFile).string());

    State& st = *s_;
    st.loaded = std::move(matrix);
    st.loaded_layout = layout;
    st.verified_file = fs::weakly_canonical(matrix_path, ec).string();
    st.layout.clear();
    st.matrix = ContributionMatrix();
    st.design = std::move(design);
    st.design_signature = signature;
    st.bound_set = std::move(bound_set);
    st.reference_ratio = ratio;
    st.targets = targets.size() == sensors ? std::move(targets) : std::vector<std::pair<Rgb, float>>{};
    st.goal.reset();
    st.candidates.reset();
    if (why) why->clear();
    return true;
}

}  // namespace ilp
