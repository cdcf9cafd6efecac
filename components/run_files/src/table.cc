#include "mrlc/table.h"

#include <iomanip>
#include <sstream>

namespace mrlc {

std::string format_table_header() {
  char line[2][160];
  std::snprintf(line[0], sizeof line[0], "%5s | %-29s | %-29s | %7s | %-9s | %6s", "trial",
                "  impedance error w_inf (52)", " tracking error e_inf", "f_max", " contact", "p_bar");
  std::snprintf(line[1], sizeof line[1], "%5s | %9s %9s %9s | %9s %9s %9s | %7s | %4s %4s | %6s", "", "m/s", "rad/s",
                "rad/s", "m", "rad", "rad", "N", "from", "to", "(16)");
  return std::string(line[0]) + "\n" + line[1];
}

std::string format_table_row(const TrialSummary& s) {
  char line[200];
  std::snprintf(line, sizeof line, "%5d | %9.3e %9.3e %9.3e | %9.3e %9.3e %9.3e | %7.3f | %4d %4d | %6.4f", s.trial,
                s.w_inf[0], s.w_inf[1], s.w_inf[2], s.e_inf[0], s.e_inf[1], s.e_inf[2], s.f_max, s.contact_first_step,
                s.contact_last_step, s.p_bar);
  return line;
}

void print_table_header(std::FILE* out) {
  std::fprintf(out, "%s\n", format_table_header().c_str());
  std::fflush(out);
}

void print_table_row(std::FILE* out, const TrialSummary& s) {
  std::fprintf(out, "%s\n", format_table_row(s).c_str());
  std::fflush(out);
}

std::string format_analysis(const ConvergenceAnalysis& a, int every_nth_trial) {
  std::ostringstream out;
  out << "convergence analysis\n"
      << "  p_bar, left side of (16)/(50) along the trajectory : " << a.p_bar
      << (a.p_bar < 1 ? "  (< 1)\n" : "  (>= 1!)\n")
      << "  lifted trial-to-trial map T of w, dimension        : " << a.lifted_dimension << " x " << a.lifted_dimension
      << "\n"
      << "  ||T||_inf (induced infinity-norm)                  : ";
  if (a.lifted_inf_norm_formed) {
    out << a.lifted_inf_norm << "\n";
  } else {
    out << "not formed (the model-based update is not causal; T is applied)\n";
  }
  out << "  spectral radius of T                               : " << a.lifted_spectral_radius << "\n"
      << "  predicted sup_j |w_2(j)| under T^k, per joint, from the observed w:\n"
      << "    " << std::setw(4) << "k" << std::setw(17) << "joint 1 [m/s]" << std::setw(17) << "joint 2 [rad/s]"
      << std::setw(17) << "joint 3 [rad/s]"
      << "\n";
  for (std::size_t k = 0; k < a.predicted_sup.size(); ++k) {
    if (k % static_cast<std::size_t>(every_nth_trial) != 0 && k + 1 != a.predicted_sup.size()) continue;
    out << "    " << std::setw(4) << k;
    for (int i = 0; i < kJoints; ++i) out << std::setw(17) << std::setprecision(4) << a.predicted_sup[k][i];
    out << "\n";
  }
  out << std::setprecision(6);
  out << "  peak growth x" << a.peak_growth << " (joint " << a.peak_joint << ", trial " << a.peak_trial << ")\n"
      << "  verdict: " << a.verdict << "\n";
  return out.str();
}

}  // namespace mrlc
