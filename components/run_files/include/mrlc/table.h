// The live per-trial table printed by the runners, and the analysis report.
#pragma once

#include <cstdio>
#include <string>

#include "mrlc/analysis.h"
#include "mrlc/trial_record.h"

namespace mrlc {

void print_table_header(std::FILE* out);
void print_table_row(std::FILE* out, const TrialSummary& summary);
/// The same row as a string, without the newline (the logger prefixes it for the launcher).
std::string format_table_row(const TrialSummary& summary);
/// The two header lines, without the final newline.
std::string format_table_header();
/// Multi-line, human-readable report of a convergence analysis.
std::string format_analysis(const ConvergenceAnalysis& analysis, int every_nth_trial = 5);

}  // namespace mrlc
