/* gp.c - kernels, kernel matrices, their gradients and GP prediction (see gp.h). */
#include "gp.h"

#include <math.h>

#include "mat.h"

void gp_sqdist_lower(const double *x, size_t ldx, size_t n, size_t q, double *r, size_t ldr)
{
    for (size_t j = 0; j < n; j++) {
        double *rc = r + j * ldr;
        for (size_t i = j; i < n; i++)
            rc[i] = 0.0;
        for (size_t k = 0; k < q; k++) {
            const double *xc = x + k * ldx;
            double xj = xc[j];
            for (size_t i = j; i < n; i++) {
                double d = xc[i] - xj;
                rc[i] += d * d;
            }
        }
    }
}

void gp_rbf_lower(const double *r, size_t ldr, size_t n, double gamma, double amp, double *e,
                  size_t lde)
{
    double c = -0.5 * gamma;
    for (size_t j = 0; j < n; j++) {
        const double *rc = r + j * ldr;
        double *ec = e + j * lde;
        for (size_t i = j; i < n; i++)
            ec[i] = amp * exp(c * rc[i]);
    }
}

void gp_fy_matrix(const double *e, size_t lde, size_t n, const gp_fy_hyp *h, double *k, size_t ldk)
{
    double noise = 1.0 / h->beta;
    for (size_t j = 0; j < n; j++) {
        const double *ec = e + j * lde;
        double *kc = k + j * ldk;
        for (size_t i = j; i < n; i++)
            kc[i] = ec[i];
        kc[j] += noise;
    }
}

void gp_fx_matrix(const double *e, size_t lde, const double *x, size_t ldx, size_t n, size_t q,
                  const gp_fx_hyp *h, double *k, size_t ldk)
{
    double noise = 1.0 / h->beta;
    for (size_t j = 0; j < n; j++) {
        const double *ec = e + j * lde;
        double *kc = k + j * ldk;
        for (size_t i = j; i < n; i++)
            kc[i] = 0.0;
        for (size_t c = 0; c < q; c++) {
            const double *xc = x + c * ldx;
            double xj = h->a_lin * xc[j];
            for (size_t i = j; i < n; i++)
                kc[i] += xc[i] * xj;
        }
        for (size_t i = j; i < n; i++)
            kc[i] += ec[i];
        kc[j] += noise;
    }
}

st_status gp_rbf_grad(double *gb, size_t ldg, const double *e, size_t lde, const double *r,
                      size_t ldr, const double *x, size_t ldx, size_t n, size_t q, double gamma,
                      int want_lin, double *rowsum, double *gx, size_t ldgx, gp_grad_sums *sums)
{
    double sum_b_off = 0.0, sum_b_diag = 0.0, sum_ger = 0.0, trace = 0.0;
    double sum_gxx_off = 0.0, sum_gxx_diag = 0.0;
    for (size_t i = 0; i < n; i++)
        rowsum[i] = 0.0;
    for (size_t j = 0; j < n; j++) {
        double *gc = gb + j * ldg;
        const double *ec = e + j * lde;
        const double *rc = r + j * ldr;
        double gjj = gc[j];
        trace += gjj;
        sum_b_diag += gjj * ec[j];
        if (want_lin) {
            double xx = 0.0;
            for (size_t c = 0; c < q; c++)
                xx += x[j + c * ldx] * x[j + c * ldx];
            sum_gxx_diag += gjj * xx;
            for (size_t i = j + 1; i < n; i++) {
                double xij = 0.0;
                for (size_t c = 0; c < q; c++)
                    xij += x[i + c * ldx] * x[j + c * ldx];
                sum_gxx_off += gc[i] * xij;
            }
        }
        gc[j] = 0.0;
        double row_j = 0.0;
        for (size_t i = j + 1; i < n; i++) {
            double b = gc[i] * ec[i];
            gc[i] = b;
            sum_b_off += b;
            sum_ger += b * rc[i];
            rowsum[i] += b;
            row_j += b;
        }
        rowsum[j] += row_j;
    }
    sums->sum_b = 2.0 * sum_b_off + sum_b_diag;
    sums->sum_ger = 2.0 * sum_ger;
    sums->trace_g = trace;
    sums->sum_gxx = want_lin ? 2.0 * sum_gxx_off + sum_gxx_diag : 0.0;

    /* gx += 2 gamma (B x - diag(B 1) x) */
    double s = 2.0 * gamma;
    st_status st = mat_symm(n, q, s, gb, ldg, x, ldx, 1.0, gx, ldgx);
    if (st != ST_OK)
        return st;
    for (size_t c = 0; c < q; c++) {
        const double *xc = x + c * ldx;
        double *gc = gx + c * ldgx;
        for (size_t i = 0; i < n; i++)
            gc[i] -= s * rowsum[i] * xc[i];
    }
    return ST_OK;
}

void gp_kvec(const double *xs, const double *x, size_t ldx, size_t n, size_t q, double gamma,
             double amp, double a_lin, double *k)
{
    double c = -0.5 * gamma;
    for (size_t i = 0; i < n; i++) {
        double r = 0.0, lin = 0.0;
        for (size_t d = 0; d < q; d++) {
            double xi = x[i + d * ldx];
            double diff = xs[d] - xi;
            r += diff * diff;
            lin += xs[d] * xi;
        }
        k[i] = amp * exp(c * r) + a_lin * lin;
    }
}

void gp_kvec_grad(const double *xs, const double *x, size_t ldx, size_t n, size_t q, double gamma,
                  double amp, double a_lin, double *dk)
{
    double c = -0.5 * gamma;
    for (size_t i = 0; i < n; i++) {
        double r = 0.0;
        for (size_t d = 0; d < q; d++) {
            double diff = xs[d] - x[i + d * ldx];
            r += diff * diff;
        }
        double rbf = amp * exp(c * r);
        for (size_t d = 0; d < q; d++) {
            double xi = x[i + d * ldx];
            dk[i + d * n] = -gamma * (xs[d] - xi) * rbf + a_lin * xi;
        }
    }
}

st_status gp_mean(const double *p, size_t ldp, size_t n, size_t dout, const double *k, double *out)
{
    return mat_gemv(1, n, dout, 1.0, p, ldp, k, 0.0, out);
}

st_status gp_var(const double *l, size_t ldl, size_t n, const double *k, double kss, double *v,
                 double *out)
{
    for (size_t i = 0; i < n; i++)
        v[i] = k[i];
    st_status st = mat_trsm_lower(l, n, ldl, v, 1, n);
    if (st != ST_OK)
        return st;
    double s = 0.0;
    for (size_t i = 0; i < n; i++)
        s += v[i] * v[i];
    *out = kss - s;
    return ST_OK;
}
