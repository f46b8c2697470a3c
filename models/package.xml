<?xml version="1.0"?>
<package format="2">
  <name>drake_contact</name>
  <version>0.1.0</version>
  <description>Models shipped with drake_contact: a KUKA iiwa 14 written from its reference data,
    a contact tool, planar test bodies and surfaces. Loaded as package://drake_contact/...</description>
  <maintainer email="drake_contact@example.org">drake_contact developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
