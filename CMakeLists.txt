cmake_minimum_required(VERSION 3.10)
project(mrtm)

find_package(catkin REQUIRED COMPONENTS message_generation std_msgs)

catkin_python_setup()

# srv/ is written by mrtm-codegen from src/mrtm/catalogue.py; the list is globbed so a
# catalogue change needs no edit here.
file(GLOB MRTM_SRV_FILES RELATIVE ${PROJECT_SOURCE_DIR}/srv ${PROJECT_SOURCE_DIR}/srv/*.srv)
file(GLOB MRTM_MSG_FILES RELATIVE ${PROJECT_SOURCE_DIR}/msg ${PROJECT_SOURCE_DIR}/msg/*.msg)
add_message_files(FILES ${MRTM_MSG_FILES})
add_service_files(FILES ${MRTM_SRV_FILES})
generate_messages(DEPENDENCIES std_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs)

file(GLOB MRTM_NODES ${PROJECT_SOURCE_DIR}/nodes/*)
catkin_install_python(PROGRAMS ${MRTM_NODES}
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# the test node of `rostest mrtm cobot.test`, run with the same Python as the nodes
catkin_install_python(PROGRAMS ${PROJECT_SOURCE_DIR}/tests/rostest/cobot_interfaces
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# config/, ontologies/, launch_scripts/, lcmtypes/: installed into share/mrtm by setup.py
# (data_files), for pip and catkin alike
