/* Reference: a hand-written velocity Verlet loop for the no-tension chain, the speed a
 * C programmer would get. Not part of granchain; used by benchmarks to show the machine's
 * limit. Build: gcc -O3 -march=native -o verlet_ref verlet_ref.c
 * Run: ./verlet_ref [N] [steps]  -> prints ns per bead-step and the final u[N/10]. */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include <xmmintrin.h>
#include <pmmintrin.h>

static double now(void) {
    struct timespec ts; clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char **argv) {
    int n = argc > 1 ? atoi(argv[1]) : 1500;
    long steps = argc > 2 ? atol(argv[2]) : 100000;
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    const double R = 5e-3, rho = 1.9e3, k = 1e7, delta0 = 5e-4, dt = 1e-8;
    const double m = rho * 4.0 / 3.0 * 3.141592653589793 * R * R * R, im = 1.0 / m;
    double *restrict u = calloc(n, sizeof(double));
    double *restrict v = calloc(n, sizeof(double));
    double *restrict a = calloc(n, sizeof(double));
    u[0] = delta0;
    a[1] = k * delta0 * im;
    double half = 0.5 * dt;
    double t0 = now();
    for (long s = 0; s < steps; s++) {
        for (int i = 1; i < n; i++) { v[i] += half * a[i]; u[i] += dt * v[i]; }
        for (int i = 1; i < n - 1; i++) {
            double d1 = u[i - 1] - u[i], d2 = u[i] - u[i + 1];
            double f1 = d1 > 0 ? k * d1 : 0.0, f2 = d2 > 0 ? k * d2 : 0.0;
            a[i] = (f1 - f2) * im;
        }
        { double d1 = u[n - 2] - u[n - 1]; a[n - 1] = (d1 > 0 ? k * d1 : 0.0) * im; }
        for (int i = 1; i < n; i++) v[i] += half * a[i];
    }
    double el = now() - t0;
    printf("%.4f ns per bead-step (N=%d, %ld steps), u[%d]=%.17g\n",
           el / ((double)n * steps) * 1e9, n, steps, n / 10, u[n / 10]);
    return 0;
}
