//! Prints the FMU's `modelDescription.xml` (scripts/build-fmu.sh packs it beside the
//! binary), from the same table of variables the binary uses.

fn main() {
    print!("{}", hydroservo_fmu::variables::model_description());
}
