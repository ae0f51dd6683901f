<?xml version="1.0"?>
<!-- aplnav's own differential-drive robot; this folder is package://aplnav_diffdrive -->
<package format="3">
  <name>aplnav_diffdrive</name>
  <version>0.1.0</version>
  <description>A differential-drive transport robot for the aplnav testbed: two driven wheels, a rear caster.</description>
  <maintainer email="aplnav@localhost">aplnav</maintainer>
  <license>Apache-2.0</license>
</package>
