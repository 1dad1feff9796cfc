/* Exercises every function of librockjoint's C ABI, error paths included: drives a short
 * direct shear test (saved half way to a checkpoint buffer, loaded and finished again) and
 * a short cyclic test, and prints their state hashes (run_ffi_test.sh compares them with
 * the same runs from the CLI, and resumes the checkpoint with the CLI); compares and
 * diagnoses the ROM on arrays of measurements (its own predictions, shifted, and with a
 * hidden cyclic degradation it lacks).
 *
 * Usage: ffi_test OUT_DIR ROM.json
 *   OUT_DIR: receives direct.toml, cyclic.toml (the configurations it ran, for the CLI)
 *   and direct.rjck (the half-way checkpoint);
 *   ROM.json: a model from `rockjoint fit`, whose prediction for 30 deg / 2 MPa, A = 0.5,
 *   N = 100 it prints (compared with `rockjoint predict`). */

#include "rockjoint.h"

#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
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
    rj_test *t = NULL;
    const char *typo = "[specimen]\nangle_deg = 15.0\nangel = 3\n";
    CHECK(rj_test_new_direct(typo, strlen(typo), 1, &t) == RJ_STATUS_INVALID_CONFIG, "typo accepted");
    CHECK(strstr(last_error(), "line 3") != NULL, "message: %s", last_error());
    CHECK(t == NULL, "handle written on failure");

    const char *negative = "[loading]\nnormal_stress_pa = -1.0e6\n";
    CHECK(rj_test_new_direct(negative, strlen(negative), 1, &t) == RJ_STATUS_INVALID_CONFIG, "negative stress");
    CHECK(strstr(last_error(), "loading.normal_stress_pa") != NULL, "message: %s", last_error());

    const char *angle = "[specimen]\nangle_deg = 80.0\n";
    CHECK(rj_test_new_direct(angle, strlen(angle), 1, &t) == RJ_STATUS_INVALID_CONFIG, "80 deg accepted");
    CHECK(strstr(last_error(), "specimen.angle_deg") != NULL, "message: %s", last_error());

    const char not_utf8[] = {'[', (char)0xff, ']', 0};
    CHECK(rj_test_new_direct(not_utf8, 3, 1, &t) == RJ_STATUS_INVALID_ARGUMENT, "bytes not UTF-8");
    CHECK(rj_test_new_direct(NULL, 5, 1, &t) == RJ_STATUS_NULL_ARGUMENT, "NULL config with a length");
    CHECK(rj_test_new_direct(typo, strlen(typo), 1, NULL) == RJ_STATUS_NULL_ARGUMENT, "NULL out handle");
    const char *empty = "";
    CHECK(rj_test_new_direct(empty, 0, RJ_MAX_THREADS + 1, &t) == RJ_STATUS_INVALID_ARGUMENT, "too many threads");
    CHECK(strstr(last_error(), "threads") != NULL, "message: %s", last_error());
    CHECK(t == NULL, "handle written on failure");

    /* Cyclic specs: every field checked before any work. */
    rj_cyclic_spec spec = {.amplitude = 1.5, .direct_peak_mpa = 3.0, .cycles = 2, .lower_bound = RJ_LOWER_BOUND_ZERO};
    CHECK(rj_test_new_cyclic(empty, 0, &spec, 1, &t) == RJ_STATUS_INVALID_ARGUMENT, "amplitude 1.5 accepted");
    CHECK(strstr(last_error(), "amplitude") != NULL, "message: %s", last_error());
    spec.amplitude = 0.5;
    spec.direct_peak_mpa = -3.0;
    CHECK(rj_test_new_cyclic(empty, 0, &spec, 1, &t) == RJ_STATUS_INVALID_ARGUMENT, "negative peak accepted");
    CHECK(strstr(last_error(), "direct_peak") != NULL, "message: %s", last_error());
    spec.direct_peak_mpa = 3.0;
    spec.lower_bound = 7;
    CHECK(rj_test_new_cyclic(empty, 0, &spec, 1, &t) == RJ_STATUS_INVALID_ARGUMENT, "lower bound 7 accepted");
    CHECK(strstr(last_error(), "lower_bound") != NULL, "message: %s", last_error());
    CHECK(rj_test_new_cyclic(empty, 0, NULL, 1, &t) == RJ_STATUS_NULL_ARGUMENT, "NULL spec");
    spec.lower_bound = RJ_LOWER_BOUND_ZERO;
    CHECK(rj_test_new_cyclic(typo, strlen(typo), &spec, 1, &t) == RJ_STATUS_INVALID_CONFIG, "typo accepted");
    CHECK(t == NULL, "handle written on failure");

    rj_event ev;
    uint64_t hash;
    size_t n = 0;
    CHECK(rj_test_advance(NULL, &ev) == RJ_STATUS_NULL_ARGUMENT, "advance NULL test");
    CHECK(rj_test_state_hash(NULL, &hash) == RJ_STATUS_NULL_ARGUMENT, "hash NULL test");
    CHECK(rj_test_checkpoint_save(NULL, NULL, 0, &n) == RJ_STATUS_NULL_ARGUMENT, "save NULL test");
    rj_test_free(NULL);

    /* Checkpoint bytes that are not one. */
    const uint8_t junk[] = "RJCKPT01 but not really a checkpoint";
    CHECK(rj_test_checkpoint_load(junk, sizeof junk, 1, &t) == RJ_STATUS_INVALID_CHECKPOINT, "junk loaded");
    CHECK(strstr(last_error(), "checkpoint") != NULL, "message: %s", last_error());
    CHECK(rj_test_checkpoint_load(NULL, 10, 1, &t) == RJ_STATUS_NULL_ARGUMENT, "NULL buffer");
    CHECK(rj_test_checkpoint_load(junk, 0, 1, &t) == RJ_STATUS_INVALID_CHECKPOINT, "empty buffer");
    CHECK(t == NULL, "handle written on failure");
}

/* Runs a test to its end; returns its state hash (0 on failure). Counts the events. */
typedef struct {
    int consolidated, rows, monotonic_rows, cycles, cycling_done;
    double peak_mpa;
    /* Where the last cycle's unloading ended (its smallest displacement). */
    double last_cycle_min_mm;
} tally;

static uint64_t finish(rj_test *t, tally *n) {
    rj_event ev;
    double last_disp = -1.0;
    do {
        rj_status s = rj_test_advance(t, &ev);
        CHECK(s == RJ_STATUS_OK, "advance: %s", last_error());
        if (s != RJ_STATUS_OK) {
            return 0;
        }
        switch (ev.kind) {
        case RJ_EVENT_KIND_CONSOLIDATED:
            n->consolidated++;
            break;
        case RJ_EVENT_KIND_POINT:
            n->rows++;
            n->monotonic_rows += ev.monotonic ? 1 : 0;
            /* Both tests load at 1 MPa or more: the servo holds it within 50 %. */
            CHECK(ev.point.normal_stress_mpa > 0.5, "normal stress %g", ev.point.normal_stress_mpa);
            if (ev.monotonic || n->cycles == 0) {
                CHECK(ev.point.shear_disp_mm != last_disp, "displacement stuck at %g", last_disp);
            }
            last_disp = ev.point.shear_disp_mm;
            if (ev.point.shear_stress_mpa > n->peak_mpa) {
                n->peak_mpa = ev.point.shear_stress_mpa;
            }
            break;
        case RJ_EVENT_KIND_CYCLE:
            n->cycles++;
            CHECK(ev.cycle.cycle == (uint32_t)n->cycles, "cycle %u is the %d-th", ev.cycle.cycle, n->cycles);
            CHECK(ev.cycle.disp_max_mm > ev.cycle.disp_min_mm, "cycle range %g..%g", ev.cycle.disp_min_mm,
                  ev.cycle.disp_max_mm);
            CHECK(ev.cycle.stress_max_mpa > 0.0, "cycle peak %g", ev.cycle.stress_max_mpa);
            n->last_cycle_min_mm = ev.cycle.disp_min_mm;
            break;
        case RJ_EVENT_KIND_CYCLING_DONE:
            n->cycling_done++;
            break;
        case RJ_EVENT_KIND_FINISHED:
            break;
        }
    } while (ev.kind != RJ_EVENT_KIND_FINISHED);
    CHECK(rj_test_advance(t, &ev) == RJ_STATUS_OK && ev.kind == RJ_EVENT_KIND_FINISHED, "after the end");
    uint64_t hash = 0;
    CHECK(rj_test_state_hash(t, &hash) == RJ_STATUS_OK, "%s", last_error());
    return hash;
}

/* Writes the configuration text of a coarse test to `path` (for the CLI) and `config`: an
 * 80 x 60 mm specimen (a quarter of the full specimen's discs), as the runs go under valgrind. */
static int write_config(const char *path, char *config, size_t size, const char *joint) {
    double factor = 0.0;
    rj_resolution_radius_factor(RJ_RESOLUTION_COARSE, &factor);
    snprintf(config, size, "[specimen]\nradius_factor = %.17g\nwidth_m = 0.08\nheight_m = 0.06\n%s", factor,
             joint);
    FILE *f = fopen(path, "w");
    CHECK(f != NULL, "cannot write %s", path);
    if (f == NULL) {
        return 0;
    }
    fputs(config, f);
    fclose(f);
    return 1;
}

/* A 0.2 mm direct shear test of a coarse 15 deg / 1 MPa joint, event by event; saved to a
 * checkpoint half way, which is loaded and finished too (same hash), and written to
 * `checkpoint_path` for `rockjoint shear --resume`. */
static void test_direct_run(const char *dir) {
    char path[512], config[512];
    snprintf(path, sizeof path, "%s/direct.toml", dir);
    if (!write_config(path, config, sizeof config,
                      "angle_deg = 15.0\nseed = 3\n[loading]\nnormal_stress_pa = 1.0e6\nmax_disp_m = 2.0e-4\n")) {
        return;
    }
    rj_test *t = NULL;
    rj_status s = rj_test_new_direct(config, strlen(config), 2, &t);
    CHECK(s == RJ_STATUS_OK && t != NULL, "rj_test_new_direct: %d %s", (int)s, last_error());
    if (t == NULL) {
        return;
    }
    /* Half way: consolidation and 5 of the 10 rows. */
    rj_event ev;
    int rows = 0;
    while (rows < 5 && rj_test_advance(t, &ev) == RJ_STATUS_OK) {
        rows += ev.kind == RJ_EVENT_KIND_POINT;
    }
    CHECK(rj_test_advance(t, NULL) == RJ_STATUS_NULL_ARGUMENT, "NULL event");

    size_t size = 0;
    CHECK(rj_test_checkpoint_save(t, NULL, 0, &size) == RJ_STATUS_BUFFER_TOO_SMALL, "size query");
    CHECK(size > 1000, "checkpoint of %zu bytes", size);
    uint8_t *buf = malloc(size);
    size_t len = 0;
    CHECK(rj_test_checkpoint_save(t, buf, size - 1, &len) == RJ_STATUS_BUFFER_TOO_SMALL && len == size,
          "one byte short: %zu", len);
    CHECK(rj_test_checkpoint_save(t, buf, size, NULL) == RJ_STATUS_NULL_ARGUMENT, "NULL len");
    CHECK(rj_test_checkpoint_save(t, buf, size, &len) == RJ_STATUS_OK && len == size, "save: %s", last_error());
    snprintf(path, sizeof path, "%s/direct.rjck", dir);
    FILE *f = fopen(path, "wb");
    CHECK(f != NULL && fwrite(buf, 1, len, f) == len, "cannot write %s", path);
    if (f != NULL) {
        fclose(f);
    }

    tally whole = {0};
    whole.rows = rows;
    whole.consolidated = 1;
    uint64_t hash = finish(t, &whole);
    CHECK(whole.consolidated == 1, "%d consolidations", whole.consolidated);
    CHECK(whole.rows == 10, "%d rows for 0.2 mm at 0.02 mm", whole.rows);
    CHECK(whole.peak_mpa > 0.2, "shear stress %g MPa", whole.peak_mpa);
    CHECK(rj_test_state_hash(t, NULL) == RJ_STATUS_NULL_ARGUMENT, "NULL hash");
    printf("state_hash %016" PRIx64 "\n", hash);
    rj_test_free(t);

    /* Damaged copies are refused; the intact one resumes with the same bits. */
    rj_test *again = NULL;
    CHECK(rj_test_checkpoint_load(buf, len - 1, 1, &again) == RJ_STATUS_INVALID_CHECKPOINT, "truncated");
    CHECK(strstr(last_error(), "truncated") != NULL, "message: %s", last_error());
    buf[len / 2] ^= 0x10;
    CHECK(rj_test_checkpoint_load(buf, len, 1, &again) == RJ_STATUS_CHECKPOINT_CORRUPT, "bit flip");
    CHECK(strstr(last_error(), "checksum") != NULL, "message: %s", last_error());
    buf[len / 2] ^= 0x10;
    /* The format version follows the 8-byte magic: another version is told apart from
       damage (a build of that version reads it). */
    buf[8] ^= 0x01;
    CHECK(rj_test_checkpoint_load(buf, len, 1, &again) == RJ_STATUS_CHECKPOINT_VERSION, "version");
    CHECK(strstr(last_error(), "format version") != NULL, "message: %s", last_error());
    buf[8] ^= 0x01;
    CHECK(again == NULL, "handle written on failure");
    s = rj_test_checkpoint_load(buf, len, 1, &again);
    CHECK(s == RJ_STATUS_OK && again != NULL, "load: %s", last_error());
    free(buf);
    if (again != NULL) {
        tally rest = {0};
        CHECK(finish(again, &rest) == hash, "resumed from the checkpoint: another state");
        CHECK(rest.rows == 5 && rest.consolidated == 0, "%d rows, %d consolidations after resuming", rest.rows,
              rest.consolidated);
        rj_test_free(again);
    }
}

/* Two cycles of a coarse 30 deg / 2 MPa joint at A = 0.5 of 2.4 MPa (the small specimen's
 * peak is ~1.8 MPa), then 0.2 mm. */
static void test_cyclic_run(const char *dir) {
    char path[512], config[512];
    snprintf(path, sizeof path, "%s/cyclic.toml", dir);
    if (!write_config(path, config, sizeof config,
                      "angle_deg = 30.0\n[loading]\nnormal_stress_pa = 2.0e6\nmax_disp_m = 2.0e-4\n")) {
        return;
    }
    rj_cyclic_spec spec = {.amplitude = 0.5, .direct_peak_mpa = 2.4, .cycles = 2, .lower_bound = RJ_LOWER_BOUND_ZERO};
    rj_test *t = NULL;
    rj_status s = rj_test_new_cyclic(config, strlen(config), &spec, 2, &t);
    CHECK(s == RJ_STATUS_OK && t != NULL, "rj_test_new_cyclic: %d %s", (int)s, last_error());
    if (t == NULL) {
        return;
    }
    tally n = {0};
    uint64_t hash = finish(t, &n);
    CHECK(n.consolidated == 1 && n.cycles == 2 && n.cycling_done == 1, "%d consolidations, %d cycles, %d ends",
          n.consolidated, n.cycles, n.cycling_done);
    /* A row every 0.02 mm of travel from where cycling left the frame (a few um past the
       origin) to 0.2 mm. */
    int expected = (int)((0.2 - n.last_cycle_min_mm) / 0.02);
    CHECK(n.monotonic_rows >= expected - 1 && n.monotonic_rows <= expected + 1,
          "%d rows after cycling from %g to 0.2 mm", n.monotonic_rows, n.last_cycle_min_mm);
    CHECK(n.rows > n.monotonic_rows, "no rows while cycling");
    printf("cyclic_state_hash %016" PRIx64 "\n", hash);
    rj_test_free(t);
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

/* Compare and diagnose on arrays: measurements made by the ROM itself (exact), shifted by
 * 0.1 MPa (RMSE 0.1), and with a hidden cyclic degradation the ROM lacks (a missing
 * effect). */
static void test_compare_and_diagnose(const char *rom_path) {
    static char json[1 << 16];
    FILE *f = fopen(rom_path, "r");
    if (f == NULL) {
        return;
    }
    size_t n = fread(json, 1, sizeof json, f);
    fclose(f);
    rj_rom *rom = NULL;
    CHECK(rj_rom_load_json(json, n, &rom) == RJ_STATUS_OK, "%s", last_error());
    if (rom == NULL) {
        return;
    }
    enum { ROWS = 48 };
    rj_measurement rows[ROWS];
    double exact[ROWS];
    const double angles[3] = {15.0, 30.0, 45.0};
    const double cycles[4] = {0.0, 50.0, 200.0, 500.0};
    const double amplitudes[4] = {0.2, 0.4, 0.6, 0.8};
    for (int k = 0; k < ROWS; k++) {
        rj_condition c = {.angle_deg = angles[k % 3],
                          .normal_stress_mpa = 1.0 + (k % 4),
                          .amplitude = amplitudes[(k / 3) % 4],
                          .cycles = cycles[(k / 12) % 4]};
        rj_prediction p;
        CHECK(rj_rom_predict(rom, &c, &p) == RJ_STATUS_OK, "%s", last_error());
        exact[k] = p.peak_mpa;
        rows[k] = (rj_measurement){.condition = c, .peak_mpa = p.peak_mpa, .residual_mpa = NAN};
    }
    double predicted[ROWS];
    rj_errors e;
    CHECK(rj_rom_compare(rom, rows, ROWS, predicted, &e) == RJ_STATUS_OK, "%s", last_error());
    CHECK(e.rmse_mpa == 0.0 && e.count == ROWS, "own predictions: RMSE %g over %zu", e.rmse_mpa, e.count);
    CHECK(memcmp(predicted, exact, sizeof exact) == 0, "predicted differs from rj_rom_predict");
    for (int k = 0; k < ROWS; k++) {
        rows[k].peak_mpa = exact[k] + 0.1;
    }
    CHECK(rj_rom_compare(rom, rows, ROWS, NULL, &e) == RJ_STATUS_OK, "%s", last_error());
    CHECK(fabs(e.rmse_mpa - 0.1) < 1e-12, "shifted by 0.1: RMSE %g", e.rmse_mpa);

    /* Bad input: no rows, NULL, a row out of range (named). */
    CHECK(rj_rom_compare(rom, rows, 0, NULL, &e) == RJ_STATUS_INVALID_ARGUMENT, "no rows");
    CHECK(rj_rom_compare(rom, NULL, 5, NULL, &e) == RJ_STATUS_NULL_ARGUMENT, "NULL rows");
    CHECK(rj_rom_compare(rom, rows, ROWS, NULL, NULL) == RJ_STATUS_NULL_ARGUMENT, "NULL errors");
    rows[7].condition.normal_stress_mpa = -2.0;
    CHECK(rj_rom_compare(rom, rows, ROWS, NULL, &e) == RJ_STATUS_INVALID_ARGUMENT, "negative stress");
    CHECK(strstr(last_error(), "rows[7]") != NULL && strstr(last_error(), "normal_stress_mpa") != NULL,
          "message: %s", last_error());
    rows[7].condition.normal_stress_mpa = 1.0 + (7 % 4);
    rows[9].peak_mpa = NAN;
    CHECK(rj_rom_compare(rom, rows, ROWS, NULL, &e) == RJ_STATUS_INVALID_ARGUMENT, "NaN peak");
    CHECK(strstr(last_error(), "rows[9]") != NULL, "message: %s", last_error());

    /* The hidden effect: measurements made by a ROM with asperity degradation (decay 2 per
     * thousand cycles, 1 % wobble), diagnosed with the same ROM without it. */
    const char *baseline =
        "{\"format\": \"rockjoint-rom\", \"version\": 1, \"effects\": [], \"params\": ["
        "{\"owner\": \"baseline\", \"name\": \"basic_friction_deg\", \"unit\": \"deg\", \"value\": 30.0},"
        "{\"owner\": \"baseline\", \"name\": \"residual_angle_fraction\","
        " \"unit\": \"- (of the surviving asperity angle)\", \"value\": 0.1}]}";
    const char *truth =
        "{\"format\": \"rockjoint-rom\", \"version\": 1, \"effects\": [\"asperity_degradation\"], \"params\": ["
        "{\"owner\": \"baseline\", \"name\": \"basic_friction_deg\", \"unit\": \"deg\", \"value\": 30.0},"
        "{\"owner\": \"baseline\", \"name\": \"residual_angle_fraction\","
        " \"unit\": \"- (of the surviving asperity angle)\", \"value\": 0.1},"
        "{\"owner\": \"asperity_degradation\", \"name\": \"decay_per_kcycle\","
        " \"unit\": \"1/(1000 cycles)\", \"value\": 2.0}]}";
    rj_rom *current = NULL, *hidden = NULL;
    CHECK(rj_rom_load_json(baseline, strlen(baseline), &current) == RJ_STATUS_OK, "baseline: %s", last_error());
    CHECK(rj_rom_load_json(truth, strlen(truth), &hidden) == RJ_STATUS_OK, "truth: %s", last_error());
    if (current == NULL || hidden == NULL) {
        rj_rom_free(current);
        rj_rom_free(hidden);
        rj_rom_free(rom);
        return;
    }
    for (int k = 0; k < ROWS; k++) {
        rj_prediction p;
        CHECK(rj_rom_predict(hidden, &rows[k].condition, &p) == RJ_STATUS_OK, "%s", last_error());
        rows[k].peak_mpa = p.peak_mpa * (1.0 + 0.01 * ((k * 7) % 5 - 2));
    }
    rj_candidate best[4];
    rj_diagnosis d;
    char why[512];
    rj_status s = rj_rom_diagnose(current, rows, ROWS, best, 4, why, sizeof why, &d);
    CHECK(s == RJ_STATUS_OK, "diagnose: %s", last_error());
    if (s == RJ_STATUS_OK) {
        CHECK(d.verdict == RJ_VERDICT_MISSING_EFFECT, "verdict %u: %s", d.verdict, why);
        CHECK(strcmp(d.effect, "asperity_degradation") == 0, "diagnosed %s: %s", d.effect, why);
        CHECK(d.quantity == RJ_QUANTITY_PEAK, "quantity %u: %s", d.quantity, why);
        CHECK(d.rule == RJ_RULE_EFFECT, "rule %u: %s", d.rule, why);
        CHECK(d.candidates >= 1 && best[0].significant, "%zu candidates", d.candidates);
        CHECK(strcmp(d.effect, best[0].effect) == 0, "verdict names %s, best is %s", d.effect, best[0].effect);
        CHECK(best[0].rmse_mpa < d.model_rmse_mpa / 2.0, "the effect takes RMSE %g to %g", d.model_rmse_mpa,
              best[0].rmse_mpa);
        CHECK(strstr(why, d.effect) != NULL, "explanation: %s", why);
        printf("diagnosed missing effect %s (RMSE %.3f -> %.3f MPa)\n", d.effect, d.model_rmse_mpa,
               best[0].rmse_mpa);
    }
    /* Two effects hidden at once, in forms unlike the ROM's (Patton with basic friction 26 deg, a
     * primary angle that shears through as exp(-sigma / 7 MPa), asperities surviving
     * exp(-(N / 700)^0.9)): the verdict names the pair, rule RJ_RULE_COMBINATION. */
    {
        for (int k = 0; k < ROWS; k++) {
            const rj_condition *c = &rows[k].condition;
            double survive = exp(-pow(c->cycles / 700.0, 0.9));
            double angle = c->angle_deg * exp(-c->normal_stress_mpa / 7.0) * survive;
            rows[k].peak_mpa = c->normal_stress_mpa * tan((26.0 + angle) * 3.14159265358979323846 / 180.0) *
                               (1.0 + 0.01 * ((k * 7) % 5 - 2));
        }
        s = rj_rom_diagnose(current, rows, ROWS, best, 4, why, sizeof why, &d);
        CHECK(s == RJ_STATUS_OK, "diagnose the pair: %s", last_error());
        if (s == RJ_STATUS_OK) {
            CHECK(d.verdict == RJ_VERDICT_MISSING_EFFECT, "verdict %u: %s", d.verdict, why);
            CHECK(d.rule == RJ_RULE_COMBINATION, "rule %u: %s", d.rule, why);
            CHECK(d.effect_count == 2, "%zu effects: %s", d.effect_count, why);
            CHECK(strcmp(d.effects[0], "asperity_degradation") == 0 && strcmp(d.effects[1], "shear_through") == 0,
                  "named %s and %s: %s", d.effects[0], d.effects[1], why);
            CHECK(strcmp(d.effect, d.effects[0]) == 0, "effect %s, effects[0] %s", d.effect, d.effects[0]);
            CHECK(d.rows_to_settle == 0, "rows to settle %zu for a missing effect", d.rows_to_settle);
            printf("diagnosed missing effects %s and %s, together\n", d.effects[0], d.effects[1]);
        }
    }
    CHECK(rj_rom_diagnose(current, rows, ROWS, NULL, 4, NULL, 0, &d) == RJ_STATUS_NULL_ARGUMENT, "NULL candidates");
    CHECK(rj_rom_diagnose(current, rows, ROWS, NULL, 0, NULL, 0, NULL) == RJ_STATUS_NULL_ARGUMENT, "NULL diagnosis");
    CHECK(rj_rom_diagnose(current, rows, 2, NULL, 0, NULL, 0, &d) == RJ_STATUS_INVALID_ARGUMENT, "two rows");
    CHECK(strlen(last_error()) > 0, "no message");
    rj_rom_free(current);
    rj_rom_free(hidden);
    rj_rom_free(rom);
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: %s OUT_DIR ROM.json\n", argv[0]);
        return 2;
    }
    test_version_and_errors();
    test_bad_configs();
    test_rom(argv[2]);
    test_compare_and_diagnose(argv[2]);
    test_direct_run(argv[1]);
    test_cyclic_run(argv[1]);
    if (failures > 0) {
        fprintf(stderr, "%d checks failed\n", failures);
        return 1;
    }
    return 0;
}
