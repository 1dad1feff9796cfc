/* Exercises every function of librockjoint's C ABI, error paths included, and drives a
 * short direct shear test whose state hash it prints (run_ffi_test.sh compares it with
 * the same run from the CLI).
 *
 * Usage: ffi_test CONFIG_OUT.toml ROM.json
 *   CONFIG_OUT.toml: written with the configuration it ran, for the CLI;
 *   ROM.json: a model from `rockjoint fit`, whose prediction for 30 deg / 2 MPa, A = 0.5,
 *   N = 100 it prints (compared with `rockjoint predict`). */

#include "rockjoint.h"

#include <inttypes.h>
#include <stdio.h>
#include <string.h>

static int failures = 0;

#define CHECK(cond, ...)                                                         \
    do {                                                                         \
        if (!(cond)) {                                                           \
            fprintf(stderr, "ffi_test.c:%d: check failed: %s: ", __LINE__, #cond); \
            fprintf(stderr, __VA_ARGS__);                                        \
            fprintf(stderr, "\n");                                               \
            failures++;                                                          \
        }                                                                        \
    } while (0)

/* The last error message (empty when none). */
static const char *last_error(void) {
    static char buf[1024];
    size_t n = 0;
    if (rj_last_error(buf, sizeof buf, &n) != RJ_STATUS_OK) {
        return "(message truncated)";
    }
    return buf;
}

static void test_version_and_errors(void) {
    CHECK(rj_version() == RJ_ABI_VERSION, "version %u", rj_version());

    double factor = 0.0;
    CHECK(rj_resolution_radius_factor(RJ_RESOLUTION_COARSE, &factor) == RJ_STATUS_OK, "%s", last_error());
    CHECK(factor > 1.0, "coarse radius factor %g", factor);
    double paper = 0.0;
    CHECK(rj_resolution_radius_factor(RJ_RESOLUTION_PAPER, &paper) == RJ_STATUS_OK, "%s", last_error());
    CHECK(paper < factor, "paper %g vs coarse %g", paper, factor);
    CHECK(rj_resolution_radius_factor(99, &factor) == RJ_STATUS_INVALID_ARGUMENT, "out-of-range resolution");
    CHECK(strstr(last_error(), "resolution") != NULL, "message: %s", last_error());
    CHECK(rj_resolution_radius_factor(RJ_RESOLUTION_COARSE, NULL) == RJ_STATUS_NULL_ARGUMENT, "NULL out");
    CHECK(strstr(last_error(), "factor is NULL") != NULL, "message: %s", last_error());

    /* rj_last_error itself: NULL buffer, empty and short buffers. */
    size_t needed = 0;
    CHECK(rj_last_error(NULL, 10, &needed) == RJ_STATUS_NULL_ARGUMENT, "NULL buffer");
    char small[4];
    CHECK(rj_last_error(small, 0, &needed) == RJ_STATUS_BUFFER_TOO_SMALL, "empty buffer");
    CHECK(rj_last_error(small, sizeof small, &needed) == RJ_STATUS_BUFFER_TOO_SMALL, "short buffer");
    CHECK(needed == strlen("factor is NULL"), "needed %zu", needed);
    CHECK(strlen(small) == 3 && strncmp(small, "fac", 3) == 0, "truncated to '%s'", small);
    CHECK(rj_last_error(small, sizeof small, NULL) == RJ_STATUS_BUFFER_TOO_SMALL, "NULL written");
}

static void test_bad_configs(void) {
    rj_direct_test *t = NULL;
    const char *typo = "[specimen]\nangle_deg = 15.0\nangel = 3\n";
    CHECK(rj_direct_new(typo, strlen(typo), 1, &t) == RJ_STATUS_INVALID_CONFIG, "typo accepted");
    CHECK(strstr(last_error(), "line 3") != NULL, "message: %s", last_error());
    CHECK(t == NULL, "handle written on failure");

    const char *negative = "[loading]\nnormal_stress_pa = -1.0e6\n";
    CHECK(rj_direct_new(negative, strlen(negative), 1, &t) == RJ_STATUS_INVALID_CONFIG, "negative stress");
    CHECK(strstr(last_error(), "loading.normal_stress_pa") != NULL, "message: %s", last_error());

    const char *angle = "[specimen]\nangle_deg = 80.0\n";
    CHECK(rj_direct_new(angle, strlen(angle), 1, &t) == RJ_STATUS_INVALID_CONFIG, "80 deg accepted");
    CHECK(strstr(last_error(), "specimen.angle_deg") != NULL, "message: %s", last_error());

    const char not_utf8[] = {'[', (char)0xff, ']', 0};
    CHECK(rj_direct_new(not_utf8, 3, 1, &t) == RJ_STATUS_INVALID_ARGUMENT, "bytes not UTF-8");
    CHECK(rj_direct_new(NULL, 5, 1, &t) == RJ_STATUS_NULL_ARGUMENT, "NULL config with a length");
    CHECK(rj_direct_new(typo, strlen(typo), 1, NULL) == RJ_STATUS_NULL_ARGUMENT, "NULL out handle");
    const char *empty = "";
    CHECK(rj_direct_new(empty, 0, RJ_MAX_THREADS + 1, &t) == RJ_STATUS_INVALID_ARGUMENT, "too many threads");
    CHECK(strstr(last_error(), "threads") != NULL, "message: %s", last_error());
    CHECK(t == NULL, "handle written on failure");

    rj_event_kind kind;
    rj_point pt;
    uint64_t hash;
    CHECK(rj_direct_advance(NULL, &kind, &pt) == RJ_STATUS_NULL_ARGUMENT, "advance NULL test");
    CHECK(rj_direct_state_hash(NULL, &hash) == RJ_STATUS_NULL_ARGUMENT, "hash NULL test");
    rj_direct_free(NULL);
}

/* A 0.2 mm direct shear test of a coarse 15 deg / 1 MPa joint, event by event. */
static void test_direct_run(const char *config_path) {
    double factor = 0.0;
    rj_resolution_radius_factor(RJ_RESOLUTION_COARSE, &factor);
    char config[512];
    snprintf(config, sizeof config,
             "[specimen]\nangle_deg = 15.0\nradius_factor = %.17g\nseed = 3\n"
             "[loading]\nnormal_stress_pa = 1.0e6\nmax_disp_m = 2.0e-4\n",
             factor);
    FILE *f = fopen(config_path, "w");
    CHECK(f != NULL, "cannot write %s", config_path);
    if (f == NULL) {
        return;
    }
    fputs(config, f);
    fclose(f);

    rj_direct_test *t = NULL;
    rj_status s = rj_direct_new(config, strlen(config), 2, &t);
    CHECK(s == RJ_STATUS_OK && t != NULL, "rj_direct_new: %d %s", (int)s, last_error());
    if (t == NULL) {
        return;
    }
    rj_event_kind kind = RJ_EVENT_KIND_CONSOLIDATED;
    rj_point pt;
    int rows = 0, consolidated = 0;
    double peak = 0.0, last_disp = 0.0;
    do {
        s = rj_direct_advance(t, &kind, &pt);
        CHECK(s == RJ_STATUS_OK, "advance: %s", last_error());
        if (s != RJ_STATUS_OK) {
            break;
        }
        if (kind == RJ_EVENT_KIND_CONSOLIDATED) {
            consolidated++;
        } else if (kind == RJ_EVENT_KIND_POINT) {
            rows++;
            CHECK(pt.shear_disp_mm > last_disp, "displacement %g after %g", pt.shear_disp_mm, last_disp);
            CHECK(pt.normal_stress_mpa > 0.8 && pt.normal_stress_mpa < 1.2, "normal stress %g", pt.normal_stress_mpa);
            last_disp = pt.shear_disp_mm;
            if (pt.shear_stress_mpa > peak) {
                peak = pt.shear_stress_mpa;
            }
        }
    } while (kind != RJ_EVENT_KIND_FINISHED);
    CHECK(consolidated == 1, "%d consolidations", consolidated);
    CHECK(rows == 10, "%d rows for 0.2 mm at 0.02 mm", rows);
    CHECK(peak > 0.2, "shear stress %g MPa", peak);
    CHECK(rj_direct_advance(t, &kind, &pt) == RJ_STATUS_OK && kind == RJ_EVENT_KIND_FINISHED, "after the end");
    CHECK(rj_direct_advance(t, NULL, &pt) == RJ_STATUS_NULL_ARGUMENT, "NULL kind");
    CHECK(rj_direct_advance(t, &kind, NULL) == RJ_STATUS_NULL_ARGUMENT, "NULL point");
    uint64_t hash = 0;
    CHECK(rj_direct_state_hash(t, &hash) == RJ_STATUS_OK, "%s", last_error());
    CHECK(rj_direct_state_hash(t, NULL) == RJ_STATUS_NULL_ARGUMENT, "NULL hash");
    printf("state_hash %016" PRIx64 "\n", hash);
    rj_direct_free(t);
}

static void test_rom(const char *rom_path) {
    static char json[1 << 16];
    FILE *f = fopen(rom_path, "r");
    CHECK(f != NULL, "cannot read %s", rom_path);
    if (f == NULL) {
        return;
    }
    size_t n = fread(json, 1, sizeof json, f);
    fclose(f);
    CHECK(n > 0 && n < sizeof json, "%zu bytes of ROM JSON", n);

    rj_rom *rom = NULL;
    const char *bad = "{\"format\": \"nothing\"}";
    CHECK(rj_rom_load_json(bad, strlen(bad), &rom) == RJ_STATUS_INVALID_CONFIG, "bad ROM accepted");
    CHECK(strstr(last_error(), "ROM JSON") != NULL, "message: %s", last_error());
    CHECK(rom == NULL, "handle written on failure");
    CHECK(rj_rom_load_json(json, n, NULL) == RJ_STATUS_NULL_ARGUMENT, "NULL out handle");
    rj_status s = rj_rom_load_json(json, n, &rom);
    CHECK(s == RJ_STATUS_OK && rom != NULL, "rj_rom_load_json: %s", last_error());
    if (rom == NULL) {
        return;
    }
    rj_condition c = {.angle_deg = 30.0, .normal_stress_mpa = 2.0, .amplitude = 0.5, .cycles = 100.0};
    rj_prediction p = {0.0, 0.0};
    CHECK(rj_rom_predict(rom, &c, &p) == RJ_STATUS_OK, "predict: %s", last_error());
    CHECK(p.peak_mpa > 0.0 && p.residual_mpa > 0.0 && p.residual_mpa <= p.peak_mpa, "prediction %g / %g",
          p.peak_mpa, p.residual_mpa);
    printf("rom_peak_mpa %.17g\n", p.peak_mpa);

    rj_condition steep = c;
    steep.angle_deg = 95.0;
    CHECK(rj_rom_predict(rom, &steep, &p) == RJ_STATUS_INVALID_ARGUMENT, "95 deg accepted");
    CHECK(strstr(last_error(), "angle_deg") != NULL, "message: %s", last_error());
    rj_condition tensile = c;
    tensile.normal_stress_mpa = -1.0;
    CHECK(rj_rom_predict(rom, &tensile, &p) == RJ_STATUS_INVALID_ARGUMENT, "negative stress accepted");
    CHECK(strstr(last_error(), "normal_stress_mpa") != NULL, "message: %s", last_error());
    CHECK(rj_rom_predict(rom, NULL, &p) == RJ_STATUS_NULL_ARGUMENT, "NULL condition");
    CHECK(rj_rom_predict(rom, &c, NULL) == RJ_STATUS_NULL_ARGUMENT, "NULL prediction");
    CHECK(rj_rom_predict(NULL, &c, &p) == RJ_STATUS_NULL_ARGUMENT, "NULL rom");
    rj_rom_free(rom);
    rj_rom_free(NULL);
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: %s CONFIG_OUT.toml ROM.json\n", argv[0]);
        return 2;
    }
    test_version_and_errors();
    test_bad_configs();
    test_rom(argv[2]);
    test_direct_run(argv[1]);
    if (failures > 0) {
        fprintf(stderr, "%d checks failed\n", failures);
        return 1;
    }
    return 0;
}
