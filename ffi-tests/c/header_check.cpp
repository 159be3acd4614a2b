// The header compiles as C++ (cpp_compat) and its functions link from C++.
#include "sphgas.h"

extern "C" int cpptest_header(void) {
    SphgasSim *sim = nullptr;
    if (sphgas_create(3, &sim) != SPHGAS_OK) return 1;
    SphgasBoundaryParams params = {};
    params.repulsion_p1 = 12;
    if (sphgas_set_boundary(sim, 2, SPHGAS_SIDE_HIGH, SPHGAS_BOUNDARY_OUTFLOW, &params) != SPHGAS_OK)
        return 2;
    SphgasStepInfo info = {};
    SphgasTotals totals = {};
    if (sphgas_totals(sim, &totals) != SPHGAS_OK || totals.mass != 0.0) return 3;
    (void)info;
    sphgas_destroy(sim);
    return sphgas_abi_version() == SPHGAS_ABI_VERSION ? 0 : 4;
}
