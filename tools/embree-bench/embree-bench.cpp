// The Embree 3 anchor of glint's BVH benchmarks (bench-only, outside the
// library). Reads the ray file that `cargo run --release --example
// bvh_vs_embree` writes (the mesh, the camera rays of the primary-ray
// benchmark, glint's hits and the lights; format in README.md), and
// prints, each as the median of --reps repetitions, one "key value" line:
//
//   build_ms.{low,medium,high}       rtcCommitScene at that build quality
//   bvh_bytes.{low,medium,high}      device memory held after the commit
//   build_peak_bytes.{...}           device memory peak during the commit
//   intersect1_mrays                 rtcIntersect1 over every camera ray
//   intersect16_coherent_mrays       rtcIntersect16, 4x4 pixel blocks,
//                                    RTC_INTERSECT_CONTEXT_FLAG_COHERENT
//   occluded1_point_mrays            rtcOccluded1, each hit to the point light
//   occluded1_area_mrays             rtcOccluded1, each hit to the area
//                                    light's stratified points
//
// plus checksums (hit counts, agreement with glint's hits per pixel, a hash
// of every shadow ray's bits, occluded counts) and the thread check: the
// most OS threads the process had and CPU time / wall time of each phase.
//
//   tools/embree-bench/build.sh
//   tools/embree-bench/embree-bench out/rays-1m.bin [--reps 5] [--threads 2]

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <dirent.h>
#include <functional>
#include <string>
#include <sys/resource.h>
#include <thread>
#include <vector>

namespace {

[[noreturn]] void die(const std::string& msg) {
    std::fprintf(stderr, "embree-bench: %s\n", msg.c_str());
    std::exit(1);
}

// ---------------------------------------------------------------- input

struct Hit {
    uint32_t pixel;
    float p[3];
    float ng[3];
};

struct Input {
    uint32_t vertices = 0, triangles = 0, width = 0, height = 0, hits = 0;
    float origin[3], near_, far_;
    float point_light[3];
    float area_center[3], area_u[3], area_v[3];
    uint32_t area_samples = 0;
    uint64_t seed = 0, area_dim = 0;
    std::vector<float> positions;
    std::vector<uint32_t> indices;
    std::vector<float> dirs;          // 3 per pixel, row-major
    std::vector<uint32_t> glint_tri;  // per pixel, UINT32_MAX = miss
    std::vector<Hit> hit;
};

struct Reader {
    FILE* f;
    std::string path;
    void bytes(void* out, size_t n) {
        if (std::fread(out, 1, n, f) != n) die(path + ": truncated ray file");
    }
    uint32_t u32() { uint32_t v; bytes(&v, 4); return v; }
    uint64_t u64() { uint64_t v; bytes(&v, 8); return v; }
    void f32s(float* out, size_t n) { bytes(out, 4 * n); }
};

Input read_input(const std::string& path) {
    FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) die(path + ": cannot open the ray file");
    Reader r{f, path};
    char magic[8];
    r.bytes(magic, 8);
    if (std::memcmp(magic, "GLNTRAYS", 8) != 0) die(path + ": not a glint ray file");
    if (r.u32() != 1) die(path + ": unknown ray file version");
    Input in;
    in.vertices = r.u32();
    in.triangles = r.u32();
    in.width = r.u32();
    in.height = r.u32();
    in.hits = r.u32();
    if (in.vertices > (1u << 28) || in.triangles > (1u << 28) || in.width > 16384 ||
        in.height > 16384 || in.hits > in.width * in.height)
        die(path + ": sizes out of range");
    r.f32s(in.origin, 3);
    r.f32s(&in.near_, 1);
    r.f32s(&in.far_, 1);
    r.f32s(in.point_light, 3);
    r.f32s(in.area_center, 3);
    r.f32s(in.area_u, 3);
    r.f32s(in.area_v, 3);
    in.area_samples = r.u32();
    in.seed = r.u64();
    in.area_dim = r.u64();
    in.positions.resize(size_t(in.vertices) * 3);
    r.f32s(in.positions.data(), in.positions.size());
    in.indices.resize(size_t(in.triangles) * 3);
    r.bytes(in.indices.data(), 4 * in.indices.size());
    for (uint32_t i : in.indices)
        if (i >= in.vertices) die(path + ": vertex index out of range");
    size_t pixels = size_t(in.width) * in.height;
    in.dirs.resize(pixels * 3);
    r.f32s(in.dirs.data(), in.dirs.size());
    in.glint_tri.resize(pixels);
    r.bytes(in.glint_tri.data(), 4 * pixels);
    in.hit.resize(in.hits);
    for (auto& h : in.hit) {
        h.pixel = r.u32();
        r.f32s(h.p, 3);
        r.f32s(h.ng, 3);
    }
    std::fclose(f);
    return in;
}

// ------------------------------------------- glint's sampling, bit for bit

uint64_t mix64(uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

uint64_t hash4(uint64_t seed, uint64_t key, uint64_t index, uint64_t dim) {
    uint64_t h = mix64(seed ^ 0x9e3779b97f4a7c15ull);
    h = mix64(h ^ key);
    h = mix64(h ^ (index * 0x2545f4914f6cdd1dull));
    return mix64(h ^ (dim * 0x5851f42d4c957f2dull));
}

void strata(uint32_t n, uint32_t& nx, uint32_t& ny) {
    n = std::max(n, 1u);
    nx = uint32_t(std::sqrt(double(n)));
    while (nx > 1 && n % nx != 0) nx--;
    nx = std::max(nx, 1u);
    ny = n / nx;
}

// sampling::stratified: the k-th of nx*ny jittered stratified points.
void stratified(uint32_t nx, uint32_t ny, uint32_t k, uint64_t seed, uint64_t key, uint64_t dim,
                float& u, float& v) {
    uint64_t h = hash4(seed, key, k, dim);
    float jx = float(h >> 40) * (1.0f / float(1ull << 24));
    float jy = float(uint32_t(h) >> 8) * (1.0f / float(1u << 24));
    float cx = float(k % nx), cy = float(k / nx);
    const float lim = 1.0f - 1.1920929e-7f;
    u = std::min((cx + jx) / float(nx), lim);
    v = std::min((cy + jy) / float(ny), lim);
}

struct ShadowRay {
    float o[3], d[3], tmax;
};

// The ray tracer's shadow ray from surface point p (geometric normal ng) to
// the light point q (raytrace::BvhShadows and lights::point_response).
// False when it is not cast (tmax <= 0).
bool shadow_ray(const float p[3], const float ng[3], const float q[3], ShadowRay& r) {
    float to[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
    float d = std::sqrt(to[0] * to[0] + to[1] * to[1] + to[2] * to[2]);
    float l[3] = {to[0] / d, to[1] / d, to[2] / d};
    float ax = std::fabs(p[0]), ay = std::fabs(p[1]), az = std::fabs(p[2]);
    float scale = 1.0f + std::max(ax, std::max(ay, az));
    float eps = 1e-4f * scale;
    float side = (ng[0] * l[0] + ng[1] * l[1] + ng[2] * l[2]) >= 0.0f ? 1.0f : -1.0f;
    float off = eps * side;
    for (int i = 0; i < 3; i++) {
        r.o[i] = p[i] + ng[i] * off;
        r.d[i] = l[i];
    }
    r.tmax = d - 2.0f * eps;
    return r.tmax > 0.0f;
}

uint64_t bits(float x) {
    uint32_t b;
    std::memcpy(&b, &x, 4);
    return b;
}

// The same order-dependent hash of a ray set as the glint side's.
uint64_t ray_hash(uint64_t h, const ShadowRay& r) {
    h = mix64(h ^ (bits(r.o[0]) | bits(r.o[1]) << 32));
    h = mix64(h ^ (bits(r.o[2]) | bits(r.d[0]) << 32));
    h = mix64(h ^ (bits(r.d[1]) | bits(r.d[2]) << 32));
    return mix64(h ^ bits(r.tmax));
}

// ---------------------------------------------------------------- timing

double now_s() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

double cpu_s() {
    rusage u;
    getrusage(RUSAGE_SELF, &u);
    return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

int os_threads() {
    int n = 0;
    if (DIR* d = opendir("/proc/self/task")) {
        while (dirent* e = readdir(d))
            if (e->d_name[0] != '.') n++;
        closedir(d);
    }
    return n;
}

std::atomic<int> max_threads{0};

void note_threads() {
    int n = os_threads();
    int m = max_threads.load();
    while (n > m && !max_threads.compare_exchange_weak(m, n)) {
    }
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Runs job(begin, end) over [0, n) in chunks of `chunk` on `threads` threads.
void parallel(size_t n, size_t chunk, int threads, const std::function<void(size_t, size_t)>& job) {
    std::atomic<size_t> next{0};
    auto work = [&] {
        note_threads();
        for (;;) {
            size_t b = next.fetch_add(chunk);
            if (b >= n) return;
            job(b, std::min(n, b + chunk));
        }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; t++) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
}

// ---------------------------------------------------------------- Embree

std::atomic<int64_t> mem_now{0}, mem_peak{0};

bool monitor(void*, ssize_t bytes, bool) {
    int64_t n = mem_now.fetch_add(bytes) + bytes;
    int64_t p = mem_peak.load();
    while (n > p && !mem_peak.compare_exchange_weak(p, n)) {
    }
    return true;
}

void on_error(void*, RTCError code, const char* str) {
    die("Embree error " + std::to_string(int(code)) + ": " + (str ? str : ""));
}

struct Phase {
    double wall = 0, cpu = 0;
    void add(double w, double c) { wall += w, cpu += c; }
};

void print_util(const char* name, const Phase& p) {
    std::printf("cpu_per_wall.%s %.3f\n", name, p.wall > 0 ? p.cpu / p.wall : 0.0);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) die("usage: embree-bench RAYFILE [--reps N] [--threads T] [--qualities low,medium,high]");
    std::string path = argv[1];
    int reps = 5, threads = 2;
    std::string qualities = "low,medium,high";
    for (int i = 2; i < argc; i++) {
        std::string a = argv[i];
        if (i + 1 >= argc) die(a + " needs a value");
        if (a == "--reps") reps = std::max(1, std::atoi(argv[++i]));
        else if (a == "--threads") threads = std::max(1, std::atoi(argv[++i]));
        else if (a == "--qualities") qualities = argv[++i];
        else die("unknown argument " + a);
    }
    Input in = read_input(path);
    std::string config = "threads=" + std::to_string(threads);
    RTCDevice dev = rtcNewDevice(config.c_str());
    if (!dev) die("rtcNewDevice failed");
    rtcSetDeviceErrorFunction(dev, on_error, nullptr);
    rtcSetDeviceMemoryMonitorFunction(dev, monitor, nullptr);
    std::printf("embree_version %ld.%ld.%ld\n",
                long(rtcGetDeviceProperty(dev, RTC_DEVICE_PROPERTY_VERSION_MAJOR)),
                long(rtcGetDeviceProperty(dev, RTC_DEVICE_PROPERTY_VERSION_MINOR)),
                long(rtcGetDeviceProperty(dev, RTC_DEVICE_PROPERTY_VERSION_PATCH)));
    std::printf("tasking_system %ld\n", long(rtcGetDeviceProperty(dev, RTC_DEVICE_PROPERTY_TASKING_SYSTEM)));
    std::printf("triangles %u\nthreads %d\nreps %d\n", in.triangles, threads, reps);

    // One geometry, shared by the scenes of every build.
    RTCGeometry geom = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    float* vb = (float*)rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                12, in.vertices);
    std::memcpy(vb, in.positions.data(), 12 * size_t(in.vertices));
    uint32_t* ib = (uint32_t*)rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0,
                                                      RTC_FORMAT_UINT3, 12, in.triangles);
    std::memcpy(ib, in.indices.data(), 12 * size_t(in.triangles));
    rtcCommitGeometry(geom);
    std::vector<float>().swap(in.positions);
    std::vector<uint32_t>().swap(in.indices);

    struct Q {
        const char* name;
        RTCBuildQuality q;
    };
    const Q all[] = {{"low", RTC_BUILD_QUALITY_LOW},
                     {"medium", RTC_BUILD_QUALITY_MEDIUM},
                     {"high", RTC_BUILD_QUALITY_HIGH}};
    RTCScene scene = nullptr;
    Phase build_phase;
    for (const Q& q : all) {
        if (qualities.find(q.name) == std::string::npos && std::strcmp(q.name, "medium") != 0) continue;
        std::vector<double> ms;
        int64_t held = 0, peak = 0;
        for (int r = 0; r < reps; r++) {
            RTCScene s = rtcNewScene(dev);
            rtcSetSceneBuildQuality(s, q.q);
            rtcAttachGeometry(s, geom);
            int64_t before = mem_now.load();
            mem_peak.store(before);
            double w0 = now_s(), c0 = cpu_s();
            rtcCommitScene(s);
            double w1 = now_s(), c1 = cpu_s();
            note_threads();
            ms.push_back(1e3 * (w1 - w0));
            build_phase.add(w1 - w0, c1 - c0);
            held = mem_now.load() - before;
            peak = mem_peak.load() - before;
            if (std::strcmp(q.name, "medium") == 0 && r == reps - 1) {
                scene = s;
            } else {
                rtcReleaseScene(s);
            }
        }
        std::printf("build_ms.%s %.2f\n", q.name, median(ms));
        std::printf("build_ms_min.%s %.2f\n", q.name, *std::min_element(ms.begin(), ms.end()));
        std::printf("bvh_bytes.%s %lld\n", q.name, (long long)held);
        std::printf("build_peak_bytes.%s %lld\n", q.name, (long long)peak);
    }
    std::fflush(stdout);

    const uint32_t W = in.width, H = in.height;
    const size_t pixels = size_t(W) * H;
    std::vector<uint32_t> prim1(pixels), prim16(pixels);
    std::vector<float> t1(pixels);
    Phase trace1_phase, trace16_phase, point_phase, area_phase;

    // rtcIntersect1, rows in chunks.
    std::vector<double> ms1;
    for (int r = 0; r < reps; r++) {
        double w0 = now_s(), c0 = cpu_s();
        parallel(H, 8, threads, [&](size_t y0, size_t y1) {
            RTCIntersectContext ctx;
            rtcInitIntersectContext(&ctx);
            for (size_t y = y0; y < y1; y++)
                for (size_t x = 0; x < W; x++) {
                    size_t i = y * W + x;
                    RTCRayHit rh;
                    rh.ray.org_x = in.origin[0];
                    rh.ray.org_y = in.origin[1];
                    rh.ray.org_z = in.origin[2];
                    rh.ray.dir_x = in.dirs[3 * i];
                    rh.ray.dir_y = in.dirs[3 * i + 1];
                    rh.ray.dir_z = in.dirs[3 * i + 2];
                    rh.ray.tnear = in.near_;
                    rh.ray.tfar = in.far_;
                    rh.ray.time = 0;
                    rh.ray.mask = 0xFFFFFFFFu;
                    rh.ray.id = 0;
                    rh.ray.flags = 0;
                    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
                    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
                    rtcIntersect1(scene, &ctx, &rh);
                    prim1[i] = rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? 0xFFFFFFFFu : rh.hit.primID;
                    t1[i] = rh.ray.tfar;
                }
        });
        double w1 = now_s(), c1 = cpu_s();
        ms1.push_back(1e3 * (w1 - w0));
        trace1_phase.add(w1 - w0, c1 - c0);
    }
    std::printf("intersect1_ms %.2f\n", median(ms1));
    std::printf("intersect1_mrays %.3f\n", pixels / (median(ms1) * 1e3));

    // rtcIntersect16 over 4x4 pixel blocks, coherent context.
    std::vector<double> ms16;
    const uint32_t bw = (W + 3) / 4, bh = (H + 3) / 4;
    for (int r = 0; r < reps; r++) {
        double w0 = now_s(), c0 = cpu_s();
        parallel(size_t(bw) * bh, 64, threads, [&](size_t b0, size_t b1) {
            RTCIntersectContext ctx;
            rtcInitIntersectContext(&ctx);
            ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
            alignas(64) RTCRayHit16 rh;
            alignas(64) int valid[16];
            for (size_t b = b0; b < b1; b++) {
                uint32_t bx = uint32_t(b % bw) * 4, by = uint32_t(b / bw) * 4;
                for (int l = 0; l < 16; l++) {
                    uint32_t x = bx + l % 4, y = by + l / 4;
                    valid[l] = (x < W && y < H) ? -1 : 0;
                    size_t i = valid[l] ? size_t(y) * W + x : 0;
                    rh.ray.org_x[l] = in.origin[0];
                    rh.ray.org_y[l] = in.origin[1];
                    rh.ray.org_z[l] = in.origin[2];
                    rh.ray.dir_x[l] = in.dirs[3 * i];
                    rh.ray.dir_y[l] = in.dirs[3 * i + 1];
                    rh.ray.dir_z[l] = in.dirs[3 * i + 2];
                    rh.ray.tnear[l] = in.near_;
                    rh.ray.tfar[l] = in.far_;
                    rh.ray.time[l] = 0;
                    rh.ray.mask[l] = 0xFFFFFFFFu;
                    rh.ray.id[l] = 0;
                    rh.ray.flags[l] = 0;
                    rh.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
                }
                rtcIntersect16(valid, scene, &ctx, &rh);
                for (int l = 0; l < 16; l++) {
                    if (!valid[l]) continue;
                    size_t i = size_t(by + l / 4) * W + bx + l % 4;
                    prim16[i] = rh.hit.geomID[l] == RTC_INVALID_GEOMETRY_ID ? 0xFFFFFFFFu : rh.hit.primID[l];
                }
            }
        });
        double w1 = now_s(), c1 = cpu_s();
        ms16.push_back(1e3 * (w1 - w0));
        trace16_phase.add(w1 - w0, c1 - c0);
    }
    std::printf("intersect16_coherent_ms %.2f\n", median(ms16));
    std::printf("intersect16_coherent_mrays %.3f\n", pixels / (median(ms16) * 1e3));

    size_t hits = 0, agree = 0, agree16 = 0;
    for (size_t i = 0; i < pixels; i++) {
        hits += prim1[i] != 0xFFFFFFFFu;
        agree += prim1[i] == in.glint_tri[i];
        agree16 += prim16[i] == prim1[i];
    }
    std::printf("primary_rays %zu\nprimary_hits %zu\n", pixels, hits);
    std::printf("primary_same_triangle_as_glint %zu\n", agree);
    std::printf("primary_intersect16_same_as_intersect1 %zu\n", agree16);

    // Shadow rays from glint's hit points.
    auto occluded = [&](const std::vector<ShadowRay>& rays, Phase& ph, const char* name) {
        std::vector<uint8_t> occ(rays.size());
        std::vector<double> ms;
        for (int r = 0; r < reps; r++) {
            double w0 = now_s(), c0 = cpu_s();
            parallel(rays.size(), 4096, threads, [&](size_t b, size_t e) {
                RTCIntersectContext ctx;
                rtcInitIntersectContext(&ctx);
                for (size_t k = b; k < e; k++) {
                    const ShadowRay& s = rays[k];
                    RTCRay ray;
                    ray.org_x = s.o[0];
                    ray.org_y = s.o[1];
                    ray.org_z = s.o[2];
                    ray.dir_x = s.d[0];
                    ray.dir_y = s.d[1];
                    ray.dir_z = s.d[2];
                    ray.tnear = 0.0f;
                    ray.tfar = s.tmax;
                    ray.time = 0;
                    ray.mask = 0xFFFFFFFFu;
                    ray.id = 0;
                    ray.flags = 0;
                    rtcOccluded1(scene, &ctx, &ray);
                    occ[k] = ray.tfar == -INFINITY;
                }
            });
            double w1 = now_s(), c1 = cpu_s();
            ms.push_back(1e3 * (w1 - w0));
            ph.add(w1 - w0, c1 - c0);
        }
        size_t n = 0;
        for (uint8_t o : occ) n += o;
        std::printf("occluded1_%s_rays %zu\n", name, rays.size());
        std::printf("occluded1_%s_occluded %zu\n", name, n);
        std::printf("occluded1_%s_ms %.2f\n", name, median(ms));
        std::printf("occluded1_%s_mrays %.3f\n", name, rays.size() / (median(ms) * 1e3));
    };
    {
        std::vector<ShadowRay> rays;
        rays.reserve(in.hits);
        uint64_t h = 0;
        for (const Hit& hit : in.hit) {
            ShadowRay s;
            if (shadow_ray(hit.p, hit.ng, in.point_light, s)) {
                rays.push_back(s);
                h = ray_hash(h, s);
            }
        }
        std::printf("occluded1_point_rayset_hash %016llx\n", (unsigned long long)h);
        occluded(rays, point_phase, "point");
    }
    {
        uint32_t nx, ny;
        strata(in.area_samples, nx, ny);
        uint32_t count = std::max(in.area_samples, 1u);
        float corner[3];
        for (int i = 0; i < 3; i++)
            corner[i] = in.area_center[i] - 0.5f * in.area_u[i] - 0.5f * in.area_v[i];
        std::vector<ShadowRay> rays;
        rays.reserve(size_t(in.hits) * count);
        uint64_t h = 0;
        for (const Hit& hit : in.hit) {
            for (uint32_t j = 0; j < count; j++) {
                float u, v;
                stratified(nx, ny, j, in.seed, hit.pixel, in.area_dim, u, v);
                float q[3];
                for (int i = 0; i < 3; i++) q[i] = corner[i] + in.area_u[i] * u + in.area_v[i] * v;
                ShadowRay s;
                if (shadow_ray(hit.p, hit.ng, q, s)) {
                    rays.push_back(s);
                    h = ray_hash(h, s);
                }
            }
        }
        std::printf("occluded1_area_rayset_hash %016llx\n", (unsigned long long)h);
        occluded(rays, area_phase, "area");
    }
    print_util("build", build_phase);
    print_util("intersect1", trace1_phase);
    print_util("intersect16", trace16_phase);
    print_util("occluded1_point", point_phase);
    print_util("occluded1_area", area_phase);
    note_threads();
    std::printf("max_os_threads %d\n", max_threads.load());
    rtcReleaseScene(scene);
    rtcReleaseGeometry(geom);
    rtcReleaseDevice(dev);
    return 0;
}
