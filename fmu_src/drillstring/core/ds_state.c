/* ds_state: the stepper's complete state: get, checked set, and the serialised form (header, checksum).
 * See dscore.h. */
#include "ds_internal.h"

#define DS_MAGIC 0x31435344u /* "DSC1" little-endian */

long ds_state_size(const ds_stepper *st) {
    return 2L * st->nf + DS_N_SCALARS + (st->ct ? DS_N_CONTACT : 0) + (st->ctrl ? DS_N_CTRL : 0);
}

void ds_state_get(const ds_stepper *st, double *out) {
    memcpy(out, st->state, (size_t)ds_state_size(st) * sizeof(double));
}

/* Every entry of a state (angles, speeds, torques, energy counters, ...) lies within +-DS_STATE_BOUND.  A run
 * reaches nowhere near it (|angle| <= |speed| t: 1e2 rad/s over 2^52 steps of 0.1 s is 5e16 rad; energies
 * torque x angle ~ 1e24 J), and it keeps every quantity computed from a state finite: outputs are entries,
 * sums of two, or (modal form) sums of n_free mode-shape multiples of entries, and the energies are squares
 * (<= 1e200) times the chain's coefficients. */
#define DS_STATE_BOUND 1e100

static const char *state_role(const ds_stepper *st, long i) {   /* what entry i of a state is */
    static const char *const scalar[DS_N_SCALARS] = {
        "the step count", "the top angle", "the top speed", "the bit torque", "the bit mode", "the surface torque",
        "the input work", "the damping dissipated energy", "the friction dissipated energy", "the motor torque",
        "the PI integral", "the mean motor torque", "the load work", "the set-point error", "the commanded torque",
        "the weight on bit", "the saturation flag", "the initial energy", "the numerically dissipated energy"};
    if (i < st->nf) return st->modal ? "a modal angle coordinate" : "an angle";
    if (i < 2L * st->nf) return st->modal ? "a modal speed coordinate" : "a speed";
    if (i < 2L * st->nf + DS_N_SCALARS) return scalar[i - 2L * st->nf];
    if (st->ct && i < 2L * st->nf + DS_N_SCALARS + DS_N_CONTACT) return "a wall-contact scalar";
    return "a controller filter state";
}

static int check_state(const ds_stepper *st, const double *in, ds_error *e) {
    long n = ds_state_size(st);
    char name[64], why[160];
    for (long i = 0; i < n; i++) {
        if (!isfin(in[i]) || fabs(in[i]) > DS_STATE_BOUND) {
            snprintf(name, sizeof name, "state[%ld]", i);
            snprintf(why, sizeof why, "%s: %s", state_role(st, i), isfin(in[i]) ? "must lie within +-1e100 (no run "
                     "comes near it; it keeps every output finite)" : "must be finite");
            return fail(e, name, in[i], why);
        }
    }
    const double *sc = in + 2 * st->nf;
    double steps = sc[DS_I_N];
    if (steps < 0.0 || steps != floor(steps) || steps > 9.0e15)
        return fail(e, "state.step_count", steps, "must be a whole number >= 0");
    double mode = sc[DS_I_MODE];
    if (mode != -1.0 && mode != 0.0 && mode != 1.0) return fail(e, "state.bit_mode", mode, "must be -1, 0 or 1");
    if (sc[DS_I_SAT] != 0.0 && sc[DS_I_SAT] != 1.0) return fail(e, "state.saturated", sc[DS_I_SAT], "must be 0 or 1");
    if (sc[DS_I_DNUM] < 0.0 || (st->theta == 0.5 && sc[DS_I_DNUM] != 0.0))
        return fail(e, "state.numerical_dissipated", sc[DS_I_DNUM], "must be >= 0 (and 0 for the trapezoidal rule)");
    if (sc[DS_I_WOB] < 0.0) return fail(e, "state.wob", sc[DS_I_WOB], "must be >= 0");
    if (st->has_bit && !st->modal && mode == 0.0 && in[2 * st->nf - 1] != 0.0)
        return fail(e, "state.bit_speed", in[2 * st->nf - 1], "must be 0 while the bit is stuck");
    return DS_OK;
}

int ds_state_set(ds_stepper *st, const double *in, ds_error *e) {
    if (!in) return fail(e, "state", 0.0, "no state given");
    if (check_state(st, in, e)) return DS_ERR;
    memmove(st->state, in, (size_t)ds_state_size(st) * sizeof(double));
    return DS_OK;
}

/* ---- serialisation: little header of fixed-width fields (host byte order, detected by the magic) */
#define HDR_BYTES (6 * 4 + 8 + 8)

size_t ds_serialized_size(const ds_stepper *st) {
    return HDR_BYTES + (size_t)ds_state_size(st) * 8 + 8;
}

int ds_serialize(const ds_stepper *st, unsigned char *buf, size_t size, ds_error *e) {
    size_t need = ds_serialized_size(st);
    if (!buf || size < need) return fail(e, "size", (double)size, "buffer smaller than ds_serialized_size");
    uint32_t hdr[6] = {DS_MAGIC, DS_SERIAL_VERSION, (uint32_t)st->n_nodes, (uint32_t)st->motor,
                       (uint32_t)st->has_bit, (uint32_t)ds_state_size(st)};
    unsigned char *p = buf;
    memcpy(p, hdr, sizeof hdr); p += sizeof hdr;
    memcpy(p, &st->h, 8); p += 8;
    memcpy(p, &st->fingerprint, 8); p += 8;
    memcpy(p, st->state, (size_t)ds_state_size(st) * 8); p += (size_t)ds_state_size(st) * 8;
    uint64_t c = fnv1a(FNV_START, buf, (size_t)(p - buf));
    memcpy(p, &c, 8);
    return DS_OK;
}

int ds_deserialize(ds_stepper *st, const unsigned char *buf, size_t size, ds_error *e) {
    size_t need = ds_serialized_size(st);
    if (!buf) return fail(e, "state", 0.0, "no serialized state given");
    if (size < HDR_BYTES) return fail(e, "size", (double)size, "serialized state truncated (shorter than the header)");
    uint32_t hdr[6];
    memcpy(hdr, buf, sizeof hdr);
    if (hdr[0] != DS_MAGIC) return fail(e, "magic", (double)hdr[0], "not a dscore serialized state (bad magic or byte order)");
    if (hdr[1] != DS_SERIAL_VERSION) return fail(e, "version", (double)hdr[1], "unsupported serialized state version (expected 1)");
    if (hdr[2] != (uint32_t)st->n_nodes) return fail(e, "n_nodes", (double)hdr[2], "serialized state is for a different number of nodes");
    if (hdr[3] != (uint32_t)st->motor) return fail(e, "motor", (double)hdr[3], "serialized state is for a different top boundary (motor flag)");
    if (hdr[4] != (uint32_t)st->has_bit) return fail(e, "has_bit", (double)hdr[4], "serialized state is for a different bit boundary");
    if (hdr[5] != (uint32_t)ds_state_size(st)) return fail(e, "state_size", (double)hdr[5], "serialized state has a different size");
    if (size != need) return fail(e, "size", (double)size, "serialized state has the wrong length (truncated or padded)");
    double h;
    uint64_t fp, c;
    memcpy(&h, buf + 24, 8);
    memcpy(&fp, buf + 32, 8);
    if (memcmp(&h, &st->h, 8) != 0) return fail(e, "h", h, "serialized state was saved with a different internal step");
    if (fp != st->fingerprint) return fail(e, "fingerprint", (double)(fp >> 11), "serialized state was saved with different model parameters");
    memcpy(&c, buf + need - 8, 8);
    if (c != fnv1a(FNV_START, buf, need - 8)) return fail(e, "checksum", (double)(c >> 11), "serialized state is corrupted (checksum mismatch)");
    double *tmp = st->scratch;
    memcpy(tmp, buf + HDR_BYTES, (size_t)ds_state_size(st) * 8);
    return ds_state_set(st, tmp, e);
}
