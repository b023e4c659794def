#include "bdl/orchestrator/commands.hpp"

int main(int argc, char** argv) { return bdl::orchestrator::main_cli(argc, argv); }
