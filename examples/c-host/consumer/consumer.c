/* The smallest program against an installed mstfl: one MSTFLTDC controller in f64 on a
 * 7-joint arm, one step from rest at the set-point. Built by consumers.sh through pkg-config
 * and through CMake's find_package(mstfl). */
#include <mstfl.h>
#include <stdalign.h>
#include <stdio.h>

int main(void) {
    static alignas(MSTFL_CONTROLLER_F64_ALIGN) unsigned char storage[MSTFL_CONTROLLER_F64_SIZE];
    MstflMstfltdcGainsF64 gains;
    MstflConfigF64 config;
    MstflNominalF64 nominal = {.kind = MSTFL_NOMINAL_CONSTANT_INERTIA};
    MstflControllerF64 *ctl = NULL;
    MstflGainError err;
    mstfl_f64_mstfltdc_gains_paper(&gains);
    mstfl_f64_config_default(&config);
    for (int i = 0; i < 7; i++) nominal.m_bar[i] = 0.5;
    MstflStatus st = mstfl_f64_create_mstfltdc(storage, sizeof storage, 7, &gains, &config, &nominal, &ctl, &err);
    if (st != MSTFL_STATUS_OK) {
        fprintf(stderr, "create: %s (%s)\n", mstfl_status_str(st), mstfl_parameter_name(err.parameter));
        return 1;
    }
    const double q[7] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7}, zero[7] = {0};
    double tau[7];
    MstflOutputF64 terms;
    st = mstfl_f64_step(ctl, 7, q, zero, q, zero, zero, 1.25e-3, tau, NULL, &terms);
    printf("consumer: mstfl ABI %u, %s, %s step: %s, tau[0] = %g N.m, %s[0] = %g\n", (unsigned)mstfl_abi_version(),
           mstfl_law_name((uint32_t)mstfl_f64_law(ctl)), "first", mstfl_status_str(st), tau[0], mstfl_term_name(MSTFL_TERM_REACHING),
           terms.terms[MSTFL_TERM_REACHING][0]);
    return st == MSTFL_STATUS_OK && tau[0] == 0.0 && terms.terms[MSTFL_TERM_REACHING][0] == 1.0 ? 0 : 1;
}
