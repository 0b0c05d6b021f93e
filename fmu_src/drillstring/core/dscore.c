/* dscore: the one C core of the drill-string model.  See dscore.h and README.md beside it.
 * C99, libm only, no global state, no allocation in ds_stepper_advance.  One concern per file:
 *   dscore.c       this file: the error record, the version, the FNV-1a hash
 *   ds_mesh.c      the string: sections, FE mesh and assembly, lumped model, Rayleigh, chain check, LDL', slots
 *   ds_topdrive.c  the top drive: parameters, gains, inertia, its step law (PI controller with the bit's law)
 *   ds_friction.c  the bit's set-valued friction law
 *   ds_stepper.c   the stepper: construction, accessors, the tridiagonal kernel, the step, virtual sensors
 *   ds_modal.c     the stepper's modal form
 *   ds_state.c     the state: get, set, serialisation
 *   ds_well_glue.c the stepper's side of the well and the wall contact (ds_well.c: the well and the contact)
 *   ds_internal.h  private: the stepper's struct and the helpers shared by these files
 */
#include "ds_internal.h"

int ds__fail(ds_error *e, const char *variable, double value, const char *message) {
    if (e) {
        size_t n = strlen(variable);
        if (n > sizeof e->variable - 1) n = sizeof e->variable - 1;
        memcpy(e->variable, variable, n);
        e->variable[n] = '\0';
        e->value = value;
        n = strlen(message);
        if (n > sizeof e->message - 1) n = sizeof e->message - 1;
        memcpy(e->message, message, n);
        e->message[n] = '\0';
    }
    return DS_ERR;
}

const char *ds_version(void) { return "dscore 1.0"; }

unsigned long long ds__fnv1a(unsigned long long h, const void *data, size_t n) {
    const unsigned char *p = (const unsigned char *)data;
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= 1099511628211ull;
    }
    return h;
}
