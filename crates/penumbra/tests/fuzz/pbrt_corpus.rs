//! The pbrt-v4 seeds: built-in scenes that use every statement, shape, material, texture and
//! light the reader knows, and the words the mutator splices in.

/// Statement keywords, shape, material, texture and light names, parameter declarations and
/// values that push the reader to its limits.
pub(super) const PBRT_WORDS: &[&str] = &[
    "WorldBegin",
    "AttributeBegin",
    "AttributeEnd",
    "TransformBegin",
    "TransformEnd",
    "ObjectBegin \"o\"",
    "ObjectEnd",
    "ObjectInstance \"o\"",
    "Include \"fuzz.pbrt\"",
    "Import \"x.pbrt\"",
    "ReverseOrientation",
    "Identity",
    "Scale -1 1 1",
    "Rotate 90 0 0 1",
    "Translate 1e38 0 0",
    "LookAt 0 0 0 0 0 0 0 1 0",
    "CoordinateSystem \"c\"",
    "CoordSysTransform \"camera\"",
    "Transform [",
    "ConcatTransform [",
    "]",
    "[",
    "\"",
    "Shape \"sphere\"",
    "Shape \"trianglemesh\"",
    "Shape \"bilinearmesh\"",
    "Shape \"disk\"",
    "Shape \"cylinder\"",
    "Shape \"plymesh\"",
    "Material \"conductor\"",
    "Material \"dielectric\"",
    "Material \"coateddiffuse\"",
    "Material \"interface\"",
    "Material \"mix\"",
    "NamedMaterial \"m\"",
    "MakeNamedMaterial \"m\"",
    "Texture \"t\" \"spectrum\" \"checkerboard\"",
    "Texture \"t\" \"float\" \"constant\"",
    "Texture \"i\" \"spectrum\" \"imagemap\"",
    "Texture \"r\" \"float\" \"imagemap\"",
    "Texture \"r\" \"float\" \"checkerboard\"",
    "Texture \"r\" \"float\" \"mix\"",
    "\"texture roughness\" \"r\"",
    "\"bool invert\" true",
    "\"float screenwindow\" [",
    "\"float frameaspectratio\"",
    "Camera \"orthographic\"",
    "\"float conedeltaangle\"",
    "\"texture reflectance\" \"t\"",
    "AreaLightSource \"diffuse\"",
    "LightSource \"infinite\"",
    "LightSource \"spot\"",
    "LightSource \"point\"",
    "LightSource \"distant\"",
    "\"point3 P\"",
    "\"integer indices\"",
    "\"normal N\"",
    "\"point2 uv\"",
    "\"float radius\"",
    "\"blackbody L\"",
    "\"spectrum eta\"",
    "\"metal-Au-eta\"",
    "\"rgb L\"",
    "\"bool twosided\" true",
    "\"integer xresolution\"",
    "\"integer pixelsamples\"",
    "\"integer maxdepth\"",
    "\"float fov\"",
    "\"string filename\"",
    "\"float roughness\"",
    "\"bool remaproughness\" false",
    "\"float scale\"",
    "-1",
    "4294967296",
    "1e300",
    "nan",
    "inf",
    "0",
    "-0",
    "3.4e38",
    "1e-45",
    "\"\"",
    "#",
];

/// The seeds.
pub(super) fn seeds() -> Vec<Vec<u8>> {
    [
        SCENE,
        "LookAt 0 0 0 0 0 1 0 1 0\nCamera \"orthographic\"\nWorldBegin\n\
         Shape \"sphere\" \"float radius\" 2\n",
        "LookAt 0 0 -5 0 0 0 0 1 0\nCamera \"orthographic\" \"float screenwindow\" [-2 1 -1 1.5]\n\
         WorldBegin\nTexture \"r\" \"float\" \"checkerboard\" \"float tex1\" 0.1 \"float tex2\" 0.5\n\
         Texture \"h\" \"float\" \"mix\" \"texture tex1\" \"r\" \"float tex2\" 0.2\n\
         Material \"dielectric\" \"texture roughness\" \"h\"\nShape \"sphere\"\n",
        "Scale -1 1 1\nLookAt 3 4 5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" [30]\n\
         Sampler \"stratified\" \"integer xsamples\" 2 \"integer ysamples\" 2\n\
         Integrator \"bdpt\" \"integer maxdepth\" 3\nPixelFilter \"mitchell\"\nWorldBegin\n\
         AttributeBegin\nMaterial \"mix\" \"string materials\" [\"a\" \"b\"]\nAttributeEnd\n",
    ]
    .iter()
    .map(|s| s.as_bytes().to_vec())
    .collect()
}

const SCENE: &str = r#"LookAt 0 1 -6  0 0 0  0 1 0
Camera "perspective" "float fov" 40 "float lensradius" 0.05 "float focaldistance" 6
Film "rgb" "integer xresolution" 8 "integer yresolution" 6 "string filename" "f.png"
Sampler "zsobol" "integer pixelsamples" 4
Integrator "volpath" "integer maxdepth" 4
PixelFilter "gaussian" "float sigma" 0.5
WorldBegin
LightSource "infinite" "blackbody L" 6500 "float scale" 0.2
LightSource "spot" "point3 from" [0 4 0] "point3 to" [0 0 0] "float coneangle" 25
LightSource "distant" "rgb L" [0.5 0.5 0.5]
Texture "checks" "spectrum" "checkerboard" "float uscale" 4 "float vscale" 4
    "rgb tex1" [0.8 0.8 0.8] "rgb tex2" [0.1 0.1 0.1]
Texture "mixed" "spectrum" "mix" "texture tex1" "checks" "rgb tex2" [1 0 0] "float amount" 0.3
Texture "rough" "float" "scale" "float tex" 0.5 "float scale" 0.5
MakeNamedMaterial "floor" "string type" "diffuse" "texture reflectance" "mixed"
MakeNamedMaterial "metal" "string type" "conductor" "spectrum eta" "metal-Ag-eta"
    "spectrum k" "metal-Ag-k" "texture roughness" "rough"
AttributeBegin
  NamedMaterial "floor"
  Shape "bilinearmesh" "point3 P" [-5 0 -5 5 0 -5 -5 0 5 5 0 5] "point2 uv" [0 0 1 0 0 1 1 1]
AttributeEnd
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [4 4 4] "bool twosided" true
  Translate 0 3 0
  ReverseOrientation
  Shape "trianglemesh" "point3 P" [-1 0 -1 1 0 -1 1 0 1 -1 0 1] "integer indices" [0 1 2 0 2 3]
      "normal N" [0 -1 0 0 -1 0 0 -1 0 0 -1 0]
AttributeEnd
ObjectBegin "post"
  NamedMaterial "metal"
  Shape "cylinder" "float radius" 0.1 "float zmin" 0 "float zmax" 1
  Shape "trianglemesh" "point3 P" [0 0 0 1 0 0 0 1 0]
ObjectEnd
AttributeBegin
  Translate 2 0 0
  ObjectInstance "post"
AttributeEnd
Material "dielectric" "float eta" 1.5 "float roughness" 0.01
Shape "sphere" "float radius" 0.5
Material "coateddiffuse" "rgb reflectance" [0.5 0.1 0.1]
TransformBegin
  Rotate -90 1 0 0
  Shape "disk" "float radius" 0.5 "float height" 0.01
TransformEnd
"#;
