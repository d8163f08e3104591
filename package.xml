<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>vlcloc</name>
  <version>0.1.0</version>
  <description>Camera-based visible light positioning: rolling-shutter stripe decoding, exact and patent two-LED solvers, Ceres refinement.</description>
  <maintainer email="dev@vlcloc.invalid">vlcloc developers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>cmake</buildtool_depend>

  <depend>eigen</depend>
  <depend>libopencv-dev</depend>
  <depend>libceres-dev</depend>
  <depend>yaml-cpp</depend>
  <test_depend>catch2</test_depend>

  <export>
    <build_type>cmake</build_type>
  </export>
</package>
