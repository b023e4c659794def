# The Python tools under tools/ that compute figures we report, tested on
# synthetic inputs. They run with the system interpreter and the
# python3-matplotlib that tools/setup installs.
add_test(NAME unit.tools.biaxial_seeds
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/biaxial_seeds_test.py
          ${PROJECT_SOURCE_DIR}/tools/biaxial_seeds.py)
set_tests_properties(unit.tools.biaxial_seeds PROPERTIES TIMEOUT 120 ENVIRONMENT "MPLBACKEND=Agg")
add_test(NAME unit.tools.plot_report_vtk
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_report_vtk_test.py
          ${PROJECT_SOURCE_DIR}/tools/plot_report.py)
set_tests_properties(unit.tools.plot_report_vtk PROPERTIES TIMEOUT 120 ENVIRONMENT "MPLBACKEND=Agg")
