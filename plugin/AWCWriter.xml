<ServerManagerConfiguration>
  <!-- AWC Writer: File > Save Data offers .awc through the WriterFactory
       hint.  The writer loops over its input's time steps itself, so
       WriteAllTimeSteps is its own property (no file-series wrapper).
       supports_parallel: offered under mpirun too, where ParaView sets the
       writer's NumberOfPieces and Piece; rank 0 merges the ranks' pieces and
       writes one file. -->
  <ProxyGroup name="writers">
    <WriterProxy name="AWCWriter"
                 class="vtkAWCWriter"
                 label="AWC Writer"
                 supports_parallel="1">
      <Documentation short_help="Write a surface mesh time series as one .awc file.">
        Compresses a time series of one surface mesh (fixed connectivity)
        into one .awc file with the AWC wavelet codec.  Every input time step
        becomes a frame with its own time value.  Cells (triangles, quads,
        polygons) are kept exactly, triangle strips become triangles, and
        every numeric point and cell array is kept losslessly.  A point count
        or connectivity that changes between steps is refused with an error
        naming the first such step.
      </Documentation>

      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type" composite_data_supported="0">
          <DataType value="vtkPolyData"/>
        </DataTypeDomain>
        <InputArrayDomain name="point_arrays" attribute_type="point" optional="1"/>
        <InputArrayDomain name="cell_arrays" attribute_type="cell" optional="1"/>
        <Documentation>The surface mesh series to write.</Documentation>
      </InputProperty>

      <StringVectorProperty name="FileName"
                            command="SetFileName"
                            number_of_elements="1">
        <Documentation>The .awc file to write.</Documentation>
      </StringVectorProperty>

      <IntVectorProperty name="WriteAllTimeSteps"
                         command="SetWriteAllTimeSteps"
                         number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>
          Write every time step of the input (default), or only the current one.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="RateMode"
                         command="SetRateMode"
                         number_of_elements="1"
                         default_values="5">
        <EnumerationDomain name="enum">
          <Entry value="5" text="Automatic"/>
          <Entry value="0" text="Bits per vertex"/>
          <Entry value="1" text="Relative RMSE"/>
          <Entry value="2" text="KG error"/>
          <Entry value="3" text="Relative max error"/>
          <Entry value="4" text="Whole-run relative RMSE"/>
        </EnumerationDomain>
        <Documentation>
          Automatic (default): BitsPerVertex geometry bits per vertex per
          frame if it is set above 0, else every frame at relative RMSE
          TargetError (1e-4 of the diagonal: the smallest file that looks
          like the original).  Or fixed geometry bits per vertex per frame
          (BitsPerVertex), or per frame the least bits meeting TargetError
          in one metric (relative RMSE and relative max error: fraction of
          the first frame's bounding-box diagonal; KG error: percent), or
          the RMSE over every vertex of every frame within TargetError,
          bits spread over the frames at an equal rate-distortion slope.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="BitsPerVertex"
                            command="SetBitsPerVertex"
                            number_of_elements="1"
                            default_values="0">
        <!-- The domain sets the slider's span: 0-32 covers unset, coarse to
             near-lossless geometry; the codec takes any value in (0, 1024],
             typed into the box (over 0-1024, 4 sat at the far left). -->
        <DoubleRangeDomain name="range" min="0" max="32"/>
        <Documentation>
          Geometry bits per vertex per frame, typically 2 (coarse) to 8
          (fine).  Under RateMode "Automatic" 0 (the default) means "not
          set": an error target instead; under "Bits per vertex" 0 means 4.
          The slider spans 0-32; any value up to 1024 can be typed.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="CompositeDecorator">
            <Expression type="or">
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="RateMode" value="0"/>
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="RateMode" value="5"/>
            </Expression>
          </PropertyWidgetDecorator>
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="TargetError"
                            command="SetTargetError"
                            number_of_elements="1"
                            default_values="0.0001">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>Error each frame must meet (the per-frame error RateModes, and Automatic without BitsPerVertex), or the whole run (Whole-run relative RMSE).</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="RateMode" value="0" inverse="1"/>
        </Hints>
      </DoubleVectorProperty>

      <IntVectorProperty name="FrameMode"
                         command="SetFrameMode"
                         number_of_elements="1"
                         default_values="1">
        <EnumerationDomain name="enum">
          <Entry value="0" text="I-frames only"/>
          <Entry value="1" text="P-frames"/>
        </EnumerationDomain>
        <Documentation>
          Every frame coded on its own (I-frames only: any budget decodes
          without drift), or frames predicted from the previous one
          (P-frames, smaller) with an I-frame every KeyframeInterval frames.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="KeyframeInterval"
                         command="SetKeyframeInterval"
                         number_of_elements="1"
                         default_values="32">
        <IntRangeDomain name="range" min="1"/>
        <Documentation>An I-frame every this many frames (P-frames mode).</Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="GroupSize"
                         command="SetGroupSize"
                         number_of_elements="1"
                         default_values="-1"
                         panel_visibility="advanced">
        <IntRangeDomain name="range" min="-1" max="256"/>
        <Documentation>P-frames mode: an anchor every this many frames after each keyframe;
the frames between are B-frames, predicted from the decoded frames on both sides, so a jump
of the time slider decodes a few frames instead of every frame since the keyframe.
0 or 1: every frame a P-frame on the one before.  -1 (default): 8 under an error target,
0 at a fixed bit rate (equal bits for every frame suit the chain).</Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="ChangingMesh"
                         command="SetChangingMesh"
                         number_of_elements="1"
                         default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="New segment"/>
          <Entry value="1" text="Refuse"/>
        </EnumerationDomain>
        <Documentation>
          What a time step whose point count or cells differ from the
          previous step's does (a torn cloth, a fracture, remeshing, bodies
          that appear). New segment: the file starts a segment there, with
          its own static part and hierarchy and an I-frame; the reader
          crosses segments transparently. A segment costs its static part
          and one I-frame: about 8 bits per vertex where the new mesh
          continues the old one (a tear: old points keep their index, new
          ones are appended), about 45-55 otherwise. Refuse: the write fails
          at that step, naming it.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="SegmentSteps"
                         command="AddSegmentStep"
                         clean_command="RemoveAllSegmentSteps"
                         repeat_command="1"
                         number_of_elements_per_command="1"
                         use_index_for_xml="0"
                         panel_visibility="advanced">
        <IntRangeDomain name="range" min="1"/>
        <Documentation>
          Time steps (0-based indices of the written steps) that start a new
          segment although the mesh is unchanged: every frame of a segment is
          coded on the segment's first frame, so a new segment helps where the
          shape has moved far from it.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="ReferenceBitsPerVertex"
                            command="SetReferenceBitsPerVertex"
                            number_of_elements="1"
                            default_values="0">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>
          Budget at which P-frames' references are reconstructed; readers at
          or above it decode without drift.  0: the full stored frame.
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="Anisotropic"
                         command="SetAnisotropic"
                         number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>Anisotropic (dihedral-angle weighted) or isotropic predictor.</Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="SecondOrderPrediction"
                         command="SetSecondOrderPrediction"
                         number_of_elements="1"
                         default_values="1"
                         panel_visibility="advanced">
        <BooleanDomain name="bool"/>
        <Documentation>P-frames predict each hierarchy level to second order (the linear
extrapolation of the two previous frames) where that leaves smaller residuals; off: from the
previous frame only.</Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="ParametricBits"
                         command="SetParametricBits"
                         number_of_elements="1"
                         default_values="0"
                         panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" max="30"/>
        <Documentation>Quantization of the first (parametric) frame, bits per coordinate (8-30).
0, the default: automatic, 10-20 bits from the mesh's edge lengths. The parametric frame only
shapes the predictor, so a coarser grid makes the file smaller at the same error.</Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="DetailScaleExponent"
                            command="SetDetailScaleExponent"
                            number_of_elements="1"
                            default_values="0.35"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0.05" max="1"/>
        <Documentation>The wavelet details are scaled by the area each one moves to this power
before the bit planes share out the bits: 0.35, the default, measured best over the benchmark
sequences; 0.5, the square root of AWC formats before 13, weighs coarse levels more.</Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="SpatialBlocks"
                         command="SetSpatialBlocks"
                         number_of_elements="1"
                         default_values="1"
                         panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" max="256"/>
        <Documentation>Cut the mesh into this many spatial blocks, each coded on its own, so that
ParaView under MPI gives each rank whole blocks and each rank decodes only its own. Seam points between blocks are stored exactly, once: blocks meet without
cracks at every budget. 1, the default: one block. 0: one block per 524,288 points. A file
of several blocks holds one mesh: a series whose mesh changes is refused.</Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="LosslessArrays"
                         command="SetLosslessArrays"
                         number_of_elements="1"
                         default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>
          Keep every point and cell array bit-exact (as a .vtp file would),
          whatever ArrayErrorMode and ArrayCodings say.  Off by default:
          floating-point arrays are then coded within a guaranteed error.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="ArrayErrorMode"
                         command="SetArrayErrorMode"
                         number_of_elements="1"
                         default_values="2">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Lossless"/>
          <Entry value="1" text="Absolute max error"/>
          <Entry value="2" text="Relative max error"/>
          <Entry value="3" text="Relative RMSE"/>
          <Entry value="4" text="Bits per value"/>
        </EnumerationDomain>
        <Documentation>
          How floating-point arrays are coded (integer arrays are always
          bit-exact).  The max-error modes are guaranteed: the writer checks
          every value of every step and stores whatever it takes to stay
          within ArrayErrorTarget (absolute, or relative to the array's range
          so far: the largest max - min of any component over this and the
          earlier steps).  Default: relative max error 1e-3, a quarter of one
          step of a 256-colour map.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="LosslessArrays" value="0"/>
        </Hints>
      </IntVectorProperty>

      <DoubleVectorProperty name="ArrayErrorTarget"
                            command="SetArrayErrorTarget"
                            number_of_elements="1"
                            default_values="0.001">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>
          The target of ArrayErrorMode: the max error (absolute or relative),
          the relative RMSE, or bits per value.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="LosslessArrays" value="0"/>
        </Hints>
      </DoubleVectorProperty>

      <StringVectorProperty name="ArrayCodings"
                            command="SetArrayCodings"
                            number_of_elements="1"
                            default_values=""
                            panel_visibility="advanced">
        <Documentation>
          Per-array codings that override ArrayErrorMode, as
          NAME=CODING;NAME=CODING with CODING one of lossless, abs-max:E,
          rel-max:E, rel-rmse:E, bpv:B, e.g.
          "Velocity=rel-max:1e-3;Pressure=abs-max:0.5".
        </Documentation>
      </StringVectorProperty>

      <IntVectorProperty name="ChooseArraysToWrite"
                         command="SetChooseArraysToWrite"
                         number_of_elements="1"
                         default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Write only the arrays selected below (default: all).</Documentation>
      </IntVectorProperty>

      <StringVectorProperty name="PointDataArrays"
                            command="GetPointDataArraySelection"
                            number_of_elements_per_command="1"
                            repeat_command="1"
                            si_class="vtkSIDataArraySelectionProperty">
        <ArrayListDomain name="array_list" input_domain_name="point_arrays">
          <RequiredProperties>
            <Property name="Input" function="Input"/>
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>Point arrays to write when ChooseArraysToWrite is on.</Documentation>
        <Hints>
          <ArraySelectionWidget icon_type="point"/>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="ChooseArraysToWrite" value="1"/>
        </Hints>
      </StringVectorProperty>

      <StringVectorProperty name="CellDataArrays"
                            command="GetCellDataArraySelection"
                            number_of_elements_per_command="1"
                            repeat_command="1"
                            si_class="vtkSIDataArraySelectionProperty">
        <ArrayListDomain name="array_list" input_domain_name="cell_arrays">
          <RequiredProperties>
            <Property name="Input" function="Input"/>
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>Cell arrays to write when ChooseArraysToWrite is on.</Documentation>
        <Hints>
          <ArraySelectionWidget icon_type="cell"/>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="ChooseArraysToWrite" value="1"/>
        </Hints>
      </StringVectorProperty>

      <IntVectorProperty name="NumberOfBlocksFromOtherRanks"
                         command="GetNumberOfBlocksFromOtherRanks"
                         information_only="1"
                         panel_visibility="never">
        <SimpleIntInformationHelper/>
        <Documentation>
          After a write under MPI with spatial blocks: how many of the
          file's blocks the other ranks encoded (each rank encodes its
          share of the blocks; rank 0 puts the file together).  0 where
          rank 0 encoded everything: serially, or with one block.
        </Documentation>
      </IntVectorProperty>

      <StringVectorProperty name="ErrorMessage"
                            command="GetErrorMessage"
                            information_only="1"
                            panel_visibility="never">
        <SimpleStringInformationHelper/>
        <Documentation>
          After a failed write: why, in one line naming the file and the time
          step; empty after a successful write.  A pvbatch script checks it
          after UpdatePipeline() and UpdatePropertyInformation() to stop on a
          failed write (docs/PARAVIEW.md).
        </Documentation>
      </StringVectorProperty>

      <Hints>
        <Property name="Input" show="0"/>
        <Property name="FileName" show="0"/>
        <WriterFactory extensions="awc"
                       file_description="AWC Compressed Mesh Sequence"/>
      </Hints>
    </WriterProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
