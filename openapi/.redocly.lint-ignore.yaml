# Problems Redocly's lint reports that are not ones (redocly.yaml has the rules).
openapi.json:
  no-illogical-composition-keywords:
    # A track feature's geometry is a MultiLineString and a sample's a Point:
    # their `type`s exclude each other, one level below where the rule looks.
    - '#/components/schemas/GroundTrackFeature/oneOf'
